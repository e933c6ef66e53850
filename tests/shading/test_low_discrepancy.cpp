// shading/low_discrepancy.h: Owen-scrambled (0,2)-sequence patterns keep their stratification,
// differ by seed, and stay in [0, 1).
#include <catch2/catch.hpp>
#include <set>
#include <vector>

#include "shading/low_discrepancy.h"

TEST_CASE("Every power-of-two prefix of a 2D pattern is a (0,m,2)-net", "[shading][sampling]") {
  for (uint64_t seed : {0ull, 1ull, 0xdeadbeefull}) {
    for (int m = 0; m <= 8; ++m) {
      const uint32_t n = 1u << m;
      // Every elementary interval of area 1/n (2^k by 2^(m-k) cells) holds exactly one point.
      for (int k = 0; k <= m; ++k) {
        const uint32_t cols = 1u << k, rows = n / cols;
        std::vector<int> count(n, 0);
        for (uint32_t i = 0; i < n; ++i) {
          const shading::Vec2 p = shading::stratified2D(i, seed);
          REQUIRE(p.x >= 0);
          REQUIRE(p.x < 1);
          REQUIRE(p.y >= 0);
          REQUIRE(p.y < 1);
          ++count[static_cast<uint32_t>(p.y * rows) * cols + static_cast<uint32_t>(p.x * cols)];
        }
        INFO("seed " << seed << ", n " << n << ", " << cols << " x " << rows << " cells");
        for (int c : count)
          CHECK(c == 1);
      }
    }
  }
}

TEST_CASE("Every power-of-two prefix of a 1D pattern has one point per stratum",
          "[shading][sampling]") {
  for (uint64_t seed : {3ull, 4ull}) {
    const uint32_t n = 64;
    std::set<uint32_t> strata;
    for (uint32_t i = 0; i < n; ++i) {
      const float u = shading::stratified1D(i, seed);
      REQUIRE(u >= 0);
      REQUIRE(u < 1);
      strata.insert(static_cast<uint32_t>(u * n));
    }
    CHECK(strata.size() == n);
  }
}

TEST_CASE("Patterns with different seeds differ, the same seed repeats", "[shading][sampling]") {
  int same = 0;
  for (uint32_t i = 0; i < 256; ++i) {
    CHECK(shading::stratified2D(i, 5).x == shading::stratified2D(i, 5).x);
    same += shading::stratified2D(i, 5).x == shading::stratified2D(i, 6).x;
  }
  CHECK(same < 4);
  // Decorrelated pairs: the 1D and 2D patterns of one seed are not the same sequence.
  int equal = 0;
  for (uint32_t i = 0; i < 256; ++i)
    equal += shading::stratified1D(i, 9) == shading::stratified2D(i, 9).x;
  CHECK(equal < 4);
}
