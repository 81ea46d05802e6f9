#include "grains/dem/contact_law.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace grains::dem {

bool Material::is_valid(std::string* why) const {
  std::ostringstream o;
  auto bad = [&](const char* key, double v, const char* need) {
    o << "material '" << name << "': " << key << " = " << v << " must be " << need;
    if (why) *why = o.str();
    return false;
  };
  if (!(density > 0) || !std::isfinite(density)) return bad("density", density, "> 0");
  if (!(kn > 0) || !std::isfinite(kn)) return bad("kn", kn, "> 0");
  if (!(kt >= 0) || !std::isfinite(kt)) return bad("kt", kt, ">= 0");
  if (!(friction >= 0) || !std::isfinite(friction)) return bad("friction", friction, ">= 0");
  if (!(rolling_friction >= 0) || !std::isfinite(rolling_friction)) return bad("rolling_friction", rolling_friction, ">= 0");
  if (!(restitution > 0 && restitution <= 1)) return bad("restitution", restitution, "in (0, 1]");
  if (!(youngs >= 0) || !std::isfinite(youngs)) return bad("youngs", youngs, ">= 0");
  if (!(poisson > -1 && poisson < 0.5)) return bad("poisson", poisson, "in (-1, 0.5)");
  return true;
}

bool ContactLawOptions::is_valid(std::string*) const { return true; }

double damping_ratio_from_restitution(double e) {
  if (e >= 1) return 0;
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

void MaterialTable::build() {
  const std::size_t n = materials.size();
  pairs.assign(n * n, PairParams{});
  any_friction = any_rolling = any_damping = false;
  auto series = [](double a, double b) { return a + b > 0 ? 2 * a * b / (a + b) : 0.0; };
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      const Material &A = materials[a], &B = materials[b];
      PairParams p;
      p.kn = series(A.kn, B.kn);
      p.kt = series(A.kt, B.kt);
      p.friction = std::min(A.friction, B.friction);
      p.rolling = std::min(A.rolling_friction, B.rolling_friction);
      p.damping_ratio = damping_ratio_from_restitution(std::min(A.restitution, B.restitution));
      if (A.youngs > 0 && B.youngs > 0) {
        p.e_star = 1.0 / ((1 - A.poisson * A.poisson) / A.youngs + (1 - B.poisson * B.poisson) / B.youngs);
        p.g_star = 1.0 / (2 * (2 - A.poisson) * (1 + A.poisson) / A.youngs +
                          2 * (2 - B.poisson) * (1 + B.poisson) / B.youngs);
      }
      any_friction |= p.friction > 0 && (p.kt > 0 || p.g_star > 0);
      any_rolling |= p.rolling > 0;
      any_damping |= p.damping_ratio > 0;
      pairs[a * n + b] = p;
    }
}

int MaterialTable::find(const std::string& name) const {
  for (std::size_t k = 0; k < materials.size(); ++k)
    if (materials[k].name == name) return static_cast<int>(k);
  return -1;
}

}  // namespace grains::dem
