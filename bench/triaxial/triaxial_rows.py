"""A triaxial run directory's CSVs as the bench scripts read them (full_status.py,
strain_table.py, summary.py): one reader, one peak, one set of shear checks."""
import csv, os


def read_rows(path):
    """triaxial.csv as a list of rows, every column a float; [] when the file is missing."""
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def peak(rows):
    """The row of the highest q/p (contact stress)."""
    return max(rows, key=lambda r: r["q_over_p"])


def shear_checks(run_dir, rows):
    """Over the shear (from 0.2 % axial strain; series.csv stage 2 after its first row): the
    servo's worst lateral stress error against 100 kPa, the worst |p / p_wall - 1| and the
    largest inertial number."""
    late = [r for r in rows if r["axial_strain"] > 0.002]
    agree = max(abs(r["p"] / r["p_wall"] - 1) for r in late)
    imax = max(r["inertial_number"] for r in late)
    with open(os.path.join(run_dir, "series.csv")) as f:
        shear = [r for r in csv.DictReader(f) if r["stage"] == "2"][1:]
    err = max(abs(float(r[f"wall_{w}_stress"]) / 1e5 - 1) for r in shear for w in ["x-", "x+", "y-", "y+"])
    return err, agree, imax
