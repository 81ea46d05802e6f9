// Counts in a library's fit report are whole numbers in range before they are cast (1e300
// cast to int is undefined behaviour, -5 cast to size_t a huge count); sieve-curve diameters
// lie in the supported range and the curve is a readable, non-empty file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "grains/library/generate.h"
#include "grains/library/library.h"

using namespace grains::library;

namespace {

Library with_fit_count(const std::string& key, const std::string& value) {
  return library_from_json(
      nlohmann::json::parse(R"({"format": "grains-library", "version": 1, "particles": [{"id": "a",
        "shape": {"r": [1, 1, 1, 1, 1, 1], "eps": [1, 1]},
        "fit": {"rms_distance": 0.1, "max_distance": 0.2, ")" + key + "\": " + value + "}}]}"),
      "x.json");
}

}  // namespace

TEST(LibraryCounts, FitReportCountsAreWholeNumbersInRange) {
  EXPECT_EQ(with_fit_count("n_points", "100").particles[0].fit->n_points, 100u);
  EXPECT_EQ(with_fit_count("iterations", "7").particles[0].fit->iterations, 7);
  for (const auto& key : {"n_points", "iterations", "starts"})
    for (const auto& value : {"1e300", "-5", "2.5", "1e19"}) {
      try {
        with_fit_count(key, value);
        ADD_FAILURE() << key << " = " << value << " accepted";
      } catch (const LibraryError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(std::string("key fit.") + key + " = "), std::string::npos) << m;
      }
    }
}

TEST(LibraryCounts, SieveCurveDiametersInTheSupportedRange) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("grains_sieve_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto curve = [&](const std::string& name, const std::string& big) {
    std::ofstream((dir / name).string()) << "diameter_mm,percent_passing\n1,0\n" << big << ",100\n";
    return (dir / name).string();
  };
  EXPECT_EQ(read_sieve_curve(curve("ok.csv", "2"), true).diameter.size(), 2u);
  try {
    read_sieve_curve(curve("huge.csv", "1e40"), true);
    ADD_FAILURE();
  } catch (const LibraryError& e) {
    EXPECT_NE(std::string(e.what()).find("huge.csv:3: diameter (mm) = 1e+40 is outside the supported range [2e-27, 2e+33]"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(read_sieve_curve(dir.string(), true), LibraryError);
  fs::remove_all(dir);
}
