#include "particles/state_checks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/errors.hpp"

namespace flowarrest {
namespace {

// How many offending atoms (or pairs) an error names; the rest are counted.
constexpr std::size_t named = 5;

// The atoms or pairs that fail one check, so that one error names several of them (a broken
// file is rarely broken at one atom only) and says what is wrong with the first.
class Offenders {
 public:
  void add(const std::string& who, const std::string& why) {
    if (names_.size() < named) names_.push_back(who);
    if (count_ == 0) first_why_ = why;
    ++count_;
  }
  void throw_if_any(const std::string& field) const {
    if (count_ == 0) return;
    std::string value;
    for (const std::string& n : names_) value += (value.empty() ? "" : ", ") + n;
    if (count_ > names_.size()) value += fmt::format(" and {} more", count_ - names_.size());
    throw InputError(field, value, first_why_);
  }

 private:
  std::vector<std::string> names_;
  std::string first_why_;
  std::size_t count_ = 0;
};

std::string text(const Vec3& v) {
  return fmt::format("({}, {}, {})", v.x(), v.y(), v.z());
}

bool finite(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

void check_numbers(const Particles& p, const std::string& source) {
  Offenders bad;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::string id = std::to_string(p.id[i]);
    if (!finite(p.position[i])) {
      bad.add(id, fmt::format("atom {}: position {} is not finite", id, text(p.position[i])));
    } else if (!finite(p.velocity[i])) {
      bad.add(id, fmt::format("atom {}: velocity {} is not finite", id, text(p.velocity[i])));
    } else if (!finite(p.omega[i])) {
      bad.add(id, fmt::format("atom {}: angular velocity {} is not finite", id, text(p.omega[i])));
    } else if (!(p.diameter[i] > 0.0) || !std::isfinite(p.diameter[i])) {
      bad.add(id,
              fmt::format("atom {}: diameter {} must be positive and finite", id, p.diameter[i]));
    } else if (!(p.density[i] > 0.0) || !std::isfinite(p.density[i]) || !std::isfinite(p.mass[i])) {
      bad.add(id, fmt::format("atom {}: density {} must be positive and finite", id, p.density[i]));
    }
  }
  bad.throw_if_any(source + ": atom id");
}

void check_inside(const Box& box, const Particles& p, const std::string& source) {
  Offenders bad;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 s = box.fractional(p.position[i]);
    if ((s.array() >= -1.0).all() && (s.array() < 2.0).all()) continue;
    const std::string id = std::to_string(p.id[i]);
    bad.add(id, fmt::format("atom {} at {} is more than a cell length outside the cell (fractional "
                            "coordinates {}; [-1, 2) is accepted): wrong units or box?",
                            id, text(p.position[i]), text(s)));
  }
  bad.throw_if_any(source + ": atom id");
}

// The pairs that overlap too deeply, found through bins of the wrapped fractional coordinates
// that are at least the largest diameter wide (perpendicular to their faces), so that a pair that
// overlaps lies in neighbouring bins: as the neighbour list's binning (neighbor/neighbor_list.cpp),
// but for any cell, however thin, and without changing the state.
void check_overlaps(const Box& box, const Particles& p, const std::string& source,
                    double max_overlap_fraction) {
  const std::size_t n = p.size();
  if (n < 2) return;
  const double cutoff = p.max_diameter();
  const Vec3 widths = box.perpendicular_widths();
  IVec3 bins;
  for (int k = 0; k < 3; ++k) bins[k] = static_cast<int>(std::clamp(widths[k] / cutoff, 1.0, 1e6));
  // At most about one bin per sphere: a dilute gas in a huge cell would otherwise allocate a grid
  // of empty bins. Fewer, larger bins still hold every overlapping pair in neighbouring bins.
  const auto bin_count = [&] { return static_cast<double>(bins.x()) * bins.y() * bins.z(); };
  while (bin_count() > static_cast<double>(n) + 27.0) {
    int k = 0;
    bins.maxCoeff(&k);
    bins[k] = std::max(1, bins[k] / 2);
  }
  // With three bins or more along every axis the bin offsets give the image; otherwise a pair
  // may meet in several images and the nearest is searched.
  const bool images_from_bins = bins.minCoeff() >= 3;
  std::vector<int> offsets[3];
  for (int k = 0; k < 3; ++k) {
    offsets[k] = bins[k] >= 3 ? std::vector<int>{-1, 0, 1}
                              : (bins[k] == 2 ? std::vector<int>{0, 1} : std::vector<int>{0});
  }
  auto coordinate = [](double x, int count) {
    return std::min(static_cast<int>(x * count), count - 1);
  };
  auto index = [&](int a, int b, int c) {
    return static_cast<std::uint32_t>((static_cast<std::size_t>(a) * bins.y() + b) * bins.z() + c);
  };

  // The wrapped positions and their bins (32-bit indices: the check runs before the run's own
  // allocations and should not add much to the peak; n is at most 1e8).
  std::vector<Vec3> r(n);
  std::vector<std::uint32_t> bin_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 s = box.fractional(p.position[i]);
    for (int k = 0; k < 3; ++k) {
      s[k] -= std::floor(s[k]);
      if (s[k] >= 1.0) s[k] = 0.0;  // round-off of the subtraction
    }
    r[i] = box.cartesian(s);
    bin_of[i] = index(coordinate(s.x(), bins.x()), coordinate(s.y(), bins.y()),
                      coordinate(s.z(), bins.z()));
  }
  const std::size_t total = static_cast<std::size_t>(bin_count());
  std::vector<std::uint32_t> start(total + 1, 0), members(n);
  for (std::size_t i = 0; i < n; ++i) ++start[bin_of[i] + 1];
  for (std::size_t b = 0; b < total; ++b) start[b + 1] += start[b];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) members[fill[bin_of[i]]++] = static_cast<std::uint32_t>(i);
  }

  Offenders bad;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t b_i = bin_of[i];
    const int own[3] = {static_cast<int>(b_i / (bins.y() * bins.z())),
                        static_cast<int>((b_i / bins.z()) % bins.y()),
                        static_cast<int>(b_i % bins.z())};
    for (int da : offsets[0]) {
      for (int db : offsets[1]) {
        for (int dc : offsets[2]) {
          const int c[3] = {own[0] + da, own[1] + db, own[2] + dc};
          IVec3 image;
          int wrapped[3];
          for (int k = 0; k < 3; ++k) {
            image[k] = c[k] < 0 ? -1 : (c[k] >= bins[k] ? 1 : 0);
            wrapped[k] = c[k] - image[k] * bins[k];
          }
          const Vec3 shift = box.image_shift(image);
          const std::uint32_t b = index(wrapped[0], wrapped[1], wrapped[2]);
          for (std::uint32_t m = start[b]; m < start[b + 1]; ++m) {
            const std::size_t j = members[m];
            if (j <= i) continue;
            const Vec3 dr =
                images_from_bins ? Vec3(r[i] - r[j] - shift) : box.minimum_image(r[i] - r[j]);
            const double distance = dr.norm();
            const double overlap = p.radius[i] + p.radius[j] - distance;
            const double smaller = std::min(p.diameter[i], p.diameter[j]);
            if (!(overlap > max_overlap_fraction * smaller)) continue;
            bad.add(fmt::format("{} and {}", p.id[i], p.id[j]),
                    fmt::format("atoms {} and {} are {} apart and overlap by {} ({:.3g}% of the "
                                "smaller diameter {}; more than {:.3g}% is refused: coincident "
                                "or deeply overlapping spheres blow the packing apart)",
                                p.id[i], p.id[j], distance, overlap, 100.0 * overlap / smaller,
                                smaller, 100.0 * max_overlap_fraction));
          }
        }
      }
    }
  }
  bad.throw_if_any(source + ": atom ids");
}

}  // namespace

void check_starting_state(const Box& box, const Particles& particles, const std::string& source,
                          double max_overlap_fraction) {
  if (!(max_overlap_fraction >= 0.0) || !std::isfinite(max_overlap_fraction)) {
    throw InputError("max_overlap_fraction", fmt::format("{}", max_overlap_fraction),
                     "must be non-negative and finite");
  }
  // In this order: the later checks need finite numbers and nearby positions.
  check_numbers(particles, source);
  check_inside(box, particles, source);
  check_overlaps(box, particles, source, max_overlap_fraction);
}

}  // namespace flowarrest
