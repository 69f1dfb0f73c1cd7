// A half Verlet list in compressed-row form: row i holds the partners j > i that lie within the
// list cutoff, each with the periodic image of j that is near i.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "box/box.hpp"

namespace flowarrest {

// Image n = (a-1, b-1, c-1) with a, b, c in {0, 1, 2} is coded as 9a + 3b + c; code 13 is n = 0.
inline constexpr int image_codes = 27;
inline constexpr std::uint8_t self_image_code = 13;
inline IVec3 image_of_code(int code) {
  return IVec3(code / 9 - 1, (code / 3) % 3 - 1, code % 3 - 1);
}
inline std::uint8_t code_of_image(const IVec3& n) {
  return static_cast<std::uint8_t>(9 * (n.x() + 1) + 3 * (n.y() + 1) + (n.z() + 1));
}

// Cartesian shifts H n of the 27 images, for the cell as it is now: the separation of a listed
// pair is r_i - r_j - shift[code].
inline std::array<Vec3, image_codes> image_shifts(const Box& box) {
  std::array<Vec3, image_codes> shifts;
  for (int code = 0; code < image_codes; ++code)
    shifts[code] = box.image_shift(image_of_code(code));
  return shifts;
}

struct PairList {
  std::vector<std::uint32_t> row_start;  // size N + 1
  std::vector<std::uint32_t> partner;
  std::vector<std::uint8_t> image;
  // The row of each pair, derived from row_start by index_owners(): lets the choice of contact
  // candidates (neighbor/candidate_pairs.hpp) run over the pairs in one flat loop instead of a
  // short loop per row, whose exits the branch predictor cannot foresee.
  std::vector<std::uint32_t> owner;

  std::size_t rows() const { return row_start.empty() ? 0 : row_start.size() - 1; }
  std::size_t pairs() const { return partner.size(); }
  void index_owners() {
    owner.resize(pairs());
    for (std::size_t i = 0; i < rows(); ++i) {
      for (std::uint32_t s = row_start[i]; s < row_start[i + 1]; ++s) {
        owner[s] = static_cast<std::uint32_t>(i);
      }
    }
  }
};

}  // namespace flowarrest
