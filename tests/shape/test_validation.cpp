// Bad shape parameters: each invalid value of each of the 8 parameters gives a ShapeError
// whose message names the parameter and the value; parsing names bad tokens and counts.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "grains/shape/poly_superellipsoid.h"

using namespace grains;

namespace {
const char* const names[8] = {"rx+", "rx-", "ry+", "ry-", "rz+", "rz-", "e1", "e2"};
const std::array<double, 8> good = {1.0, 0.5, 0.5, 2.5, 0.5, 1.7, 0.6, 1.4};

std::string error_of(const std::array<double, 8>& p) {
  try {
    PolySuperellipsoid::from_params(p);
  } catch (const ShapeError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Validation, EveryInvalidValueOfEveryParameterNamesIt) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 8; ++i) {
    std::vector<double> bad = {0.0, -1.0, -0.0, nan, inf, -inf, -1e-300};
    if (i >= 6) bad.insert(bad.end(), {2.0, 2.5, 1e9});
    for (double b : bad) {
      auto p = good;
      p[i] = b;
      const std::string msg = error_of(p);
      SCOPED_TRACE(::testing::Message() << "parameter " << names[i] << " = " << b);
      ASSERT_FALSE(msg.empty()) << "no error";
      EXPECT_NE(msg.find(std::string("shape parameter ") + names[i] + " "), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
    }
  }
  EXPECT_EQ(error_of(good), "");
}

TEST(Validation, AcceptsTheWholeOpenRange) {
  EXPECT_NO_THROW(PolySuperellipsoid::superellipsoid(1e-300, 1e300, 1, 1e-6, 1.999999));
  EXPECT_NO_THROW(PolySuperellipsoid::superellipsoid(1, 1, 1, std::nextafter(2.0, 0.0), 4.9e-324));
}

TEST(Validation, ParseNamesTheBadToken) {
  auto err = [](const std::string& text) {
    try {
      PolySuperellipsoid::parse(text);
    } catch (const ShapeError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("1,1,1,1,1,x,1,1").find("rz-"), std::string::npos);
  EXPECT_NE(err("1,1,1,1,1,1,1").find("7 values"), std::string::npos);
  EXPECT_NE(err("1,1,1,1,1,1,1,1,1").find("more than 8"), std::string::npos);
  EXPECT_NE(err("1,1,1,1,1,1,nan,1").find("e1"), std::string::npos);
  EXPECT_NE(err("1,1,1,inf,1,1,1,1").find("ry-"), std::string::npos);
  EXPECT_NE(err("1,1,1,1,1,1,1,0").find("e2"), std::string::npos);
  EXPECT_NE(err("1,1,1,1,1,1,1,1.5x").find("e2"), std::string::npos);
  EXPECT_EQ(err("1 0.5, 0.5 2.5,0.5,1.7,0.6,1.4"), "");
  EXPECT_EQ(PolySuperellipsoid::parse("1,0.5,0.5,2.5,0.5,1.7,0.6,1.4"),
            PolySuperellipsoid({1, 0.5, 0.5, 2.5, 0.5, 1.7}, 0.6, 1.4));
}

TEST(Validation, KnowsItsKind) {
  EXPECT_EQ(PolySuperellipsoid::sphere(2).kind(), ShapeKind::Sphere);
  EXPECT_EQ(PolySuperellipsoid::ellipsoid(1, 2, 3).kind(), ShapeKind::Ellipsoid);
  EXPECT_EQ(PolySuperellipsoid({1, 2, 1, 1, 1, 1}, 1, 1).kind(), ShapeKind::PolyEllipsoid);
  EXPECT_EQ(PolySuperellipsoid::superellipsoid(1, 1, 1, 0.5, 1).kind(), ShapeKind::Superellipsoid);
  EXPECT_EQ(PolySuperellipsoid({1, 2, 1, 1, 1, 1}, 1, 0.5).kind(), ShapeKind::PolySuperellipsoid);
}
