// Counts in a library's fit report are whole numbers in range before they are cast: 1e300
// cast to int is undefined behaviour, -5 cast to size_t a huge count.
#include <gtest/gtest.h>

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
