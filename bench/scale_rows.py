#!/usr/bin/python3
"""One CSV row per rank of a decomposed run (bench/scale.sh counts): the rank's share from the
summary lines of `grains run` and its MPI calls from bench/scale_mpi_counts.c's files.
   scale_rows.py LOG COUNTS_PREFIX RANKS [header]"""
import re
import sys

HEADER = ("ranks,rank,grains,ghosts,migrations,exchange_s,total_s,summary_bytes,p2p_messages,p2p_bytes,"
          "allreduce_calls,allreduce_bytes,alltoall_calls,other_collectives,wait_s,collective_s,steps")


def main():
    if len(sys.argv) > 4:
        print(HEADER)
    log, prefix, ranks = sys.argv[1], sys.argv[2], int(sys.argv[3])
    text = open(log).read()
    # The steps this run made (a packing settled by SIGTERM resumes a few steps into its stage).
    steps = int(re.search(r"^grains run: (\d+) steps of", text, re.M).group(1))
    share = {}
    for m in re.finditer(r"^  rank (\d+): (\d+) grains \([^)]*\), (\d+) ghosts, (\d+) migrations, ([0-9.]+) s of "
                         r"([0-9.]+) s in exchanges, ([0-9.e+]+) bytes (?:in \d+ messages )?sent", text, re.M):
        share[int(m.group(1))] = m.groups()[1:]
    if ranks == 1:
        m = re.search(r"^grains run: \d+ steps of (\d+) particles in ([0-9.]+) s", text, re.M)
        share[0] = (m.group(1), "0", "0", "0", m.group(2), "0")
    if len(share) != ranks:
        sys.exit(f"scale_rows.py: {log}: {len(share)} rank lines, expected {ranks}")
    for r in range(ranks):
        calls = {}
        for line in open(f"{prefix}.{r}"):
            name, n, b, s = line.strip().split(",")
            calls[name] = (int(n), int(b), float(s))
        other = sum(calls[k][0] for k in ("allgather", "allgatherv", "bcast", "barrier"))
        wait = calls["waitall"][2] + calls["isend"][2] + calls["irecv"][2]
        coll = sum(calls[k][2] for k in ("allreduce", "allgather", "allgatherv", "alltoall", "bcast", "barrier"))
        g, gh, mig, ex, tot, by = share[r]
        print(f"{ranks},{r},{g},{gh},{mig},{ex},{tot},{by},{calls['isend'][0]},{calls['isend'][1]},"
              f"{calls['allreduce'][0]},{calls['allreduce'][1]},{calls['alltoall'][0]},{other},{wait:.4f},{coll:.4f},{steps}")


main()
