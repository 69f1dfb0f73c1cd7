#include "neighbor/neighbor_list.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/chunks.hpp"
#include "core/errors.hpp"
#include "neighbor/displacement_bounds.hpp"
#include "neighbor/displacement_probe.hpp"

namespace flowarrest {

namespace {

// The largest squared non-affine displacements of the spheres [begin, end) since the list's build
// and since the candidates' choice (integrate/displacement_probe.hpp). A function of its own,
// taking everything as arguments, so that the loop vectorises: written in the lambda of the
// parallel loop it stayed scalar, GCC reloading the captured pointers in every iteration (3.0 ns
// per particle-step at N = 10^4, docs/performance.md).
std::array<double, 2> largest_displacements(const Box& box, const std::vector<Vec3>& position,
                                            const std::vector<Vec3>& built_positions,
                                            const std::vector<Vec3>& chosen_positions,
                                            std::size_t begin, std::size_t end) {
  const double* const r = position.data()->data();
  const double* const built = built_positions.data()->data();
  const double* const chosen = chosen_positions.data()->data();
  const CellFrame frame(box);
  // The maxima as integers, as the drifts' probes take them: Clang vectorises no floating-point
  // maximum, even under `omp simd`.
  std::uint64_t list_bits = 0, candidate_bits = 0;
  for (std::size_t i = begin; i < end; ++i) {
    take_displacements(frame, r[3 * i], r[3 * i + 1], r[3 * i + 2], built, chosen, i, list_bits,
                       candidate_bits);
  }
  return {std::bit_cast<double>(list_bits), std::bit_cast<double>(candidate_bits)};
}

}  // namespace

NeighborList::NeighborList(double skin, double candidate_gap)
    : skin_(skin), candidate_gap_(std::min(candidate_gap, skin)) {
  if (!(skin >= 0.0) || !std::isfinite(skin)) {
    throw InputError("skin", std::to_string(skin), "must be non-negative and finite");
  }
  // A positive gap, so that a pair at the contact distance within round-off (the force loop and
  // the choice may round its distance differently) is a candidate.
  if (!(candidate_gap > 0.0) || !std::isfinite(candidate_gap)) {
    throw InputError("candidate gap", std::to_string(candidate_gap), "must be positive and finite");
  }
}

void NeighborList::build(const Box& box, Particles& particles) {
  const std::size_t n = particles.size();
  max_contact_ = particles.max_diameter();
  const double cutoff = max_contact_ + skin_;
  const Vec3 widths = box.perpendicular_widths();
  if (widths.minCoeff() < 2.0 * cutoff) {
    throw SimulationError("neighbor list: the cell is " + std::to_string(widths.minCoeff()) +
                          " thick, less than twice the list cutoff " + std::to_string(cutoff));
  }
  std::swap(previous_, list_);
  built_positions_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    box.wrap(particles.position[i], particles.image[i]);
    built_positions_[i] = box.fractional(particles.position[i]);
  }
  built_h_inv_ = box.h_inv();

  IVec3 bins;
  for (int k = 0; k < 3; ++k) {
    // Cap the bin count so that a very dilute gas does not allocate a huge grid.
    bins[k] = static_cast<int>(std::min(widths[k] / cutoff, 512.0));
  }
  if (bins.minCoeff() >= 3) {
    build_binned(box, particles, bins);
  } else {
    build_all_pairs(box, particles);
  }
  list_.index_owners();
  ++builds_;
  choose_candidates(box, particles);
}

void NeighborList::choose_candidates(const Box& box, const Particles& particles, int threads) {
  flowarrest::choose_candidates(box, particles, list_, candidate_gap_, candidates_, threads);
  chosen_positions_.resize(particles.size());
  for_each_chunk(particles.size(), threads, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      chosen_positions_[i] = box.fractional(particles.position[i]);
    }
  });
  chosen_h_inv_ = box.h_inv();
  ++candidate_choices_;
}

void NeighborList::build_binned(const Box& box, const Particles& particles, const IVec3& bins) {
  const std::size_t n = particles.size();
  const std::size_t bin_count = static_cast<std::size_t>(bins.x()) * bins.y() * bins.z();
  auto bin_coordinate = [](double s, int count) {
    return std::min(static_cast<int>(s * count), count - 1);
  };
  auto bin_index = [&bins](int a, int b, int c) {
    return (static_cast<std::size_t>(a) * bins.y() + b) * bins.z() + c;
  };

  // Counting sort of the particles into bins.
  bin_of_.resize(n);
  bin_start_.assign(bin_count + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& s = built_positions_[i];
    bin_of_[i] = static_cast<std::uint32_t>(bin_index(bin_coordinate(s.x(), bins.x()),
                                                      bin_coordinate(s.y(), bins.y()),
                                                      bin_coordinate(s.z(), bins.z())));
    ++bin_start_[bin_of_[i] + 1];
  }
  for (std::size_t b = 0; b < bin_count; ++b) bin_start_[b + 1] += bin_start_[b];
  bin_members_.resize(n);
  {
    std::vector<std::uint32_t> fill(bin_start_.begin(), bin_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      bin_members_[fill[bin_of_[i]]++] = static_cast<std::uint32_t>(i);
  }

  const auto shifts = image_shifts(box);
  list_.row_start.assign(n + 1, 0);
  list_.partner.clear();
  list_.image.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& s = built_positions_[i];
    const int bi[3] = {bin_coordinate(s.x(), bins.x()), bin_coordinate(s.y(), bins.y()),
                       bin_coordinate(s.z(), bins.z())};
    const Vec3& ri = particles.position[i];
    for (int da = -1; da <= 1; ++da) {
      for (int db = -1; db <= 1; ++db) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int c[3] = {bi[0] + da, bi[1] + db, bi[2] + dc};
          IVec3 image;
          int wrapped[3];
          for (int k = 0; k < 3; ++k) {
            image[k] = c[k] < 0 ? -1 : (c[k] >= bins[k] ? 1 : 0);
            wrapped[k] = c[k] - image[k] * bins[k];
          }
          const std::uint8_t code = code_of_image(image);
          const std::size_t b = bin_index(wrapped[0], wrapped[1], wrapped[2]);
          for (std::uint32_t m = bin_start_[b]; m < bin_start_[b + 1]; ++m) {
            const std::uint32_t j = bin_members_[m];
            if (j <= i) continue;
            const double reach = particles.radius[i] + particles.radius[j] + skin_;
            if ((ri - particles.position[j] - shifts[code]).squaredNorm() < reach * reach) {
              list_.partner.push_back(j);
              list_.image.push_back(code);
            }
          }
        }
      }
    }
    list_.row_start[i + 1] = static_cast<std::uint32_t>(list_.partner.size());
  }
}

void NeighborList::build_all_pairs(const Box& box, const Particles& particles) {
  const std::size_t n = particles.size();
  const auto shifts = image_shifts(box);
  list_.row_start.assign(n + 1, 0);
  list_.partner.clear();
  list_.image.clear();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double reach = particles.radius[i] + particles.radius[j] + skin_;
      const Vec3 dr = particles.position[i] - particles.position[j];
      for (int code = 0; code < image_codes; ++code) {
        if ((dr - shifts[code]).squaredNorm() < reach * reach) {
          list_.partner.push_back(static_cast<std::uint32_t>(j));
          list_.image.push_back(static_cast<std::uint8_t>(code));
        }
      }
    }
    list_.row_start[i + 1] = static_cast<std::uint32_t>(list_.partner.size());
  }
}

bool NeighborList::has_references(std::size_t particles) const {
  return builds_ > 0 && built_positions_.size() == particles &&
         chosen_positions_.size() == particles;
}

DisplacementProbe NeighborList::probe(std::vector<std::array<double, 2>>& chunk_max) const {
  chunk_max.assign(std::max<std::size_t>(1, chunk_count(built_positions_.size())), {0.0, 0.0});
  return DisplacementProbe{built_positions_.data(), chosen_positions_.data(), &chunk_max};
}

NeighborList::Staleness NeighborList::staleness(const Box& box, const Particles& particles,
                                                int threads) const {
  if (!has_references(particles.size())) return Staleness{true, true};
  thread_local std::vector<std::array<double, 2>> chunk_max_storage;
  std::vector<std::array<double, 2>>& chunk_max = chunk_max_storage;
  displacement_maxima(box, particles, threads, chunk_max);
  return staleness_from(box, chunk_max);
}

void NeighborList::displacement_maxima(const Box& box, const Particles& particles, int threads,
                                       std::vector<std::array<double, 2>>& chunk_max) const {
  const std::size_t n = particles.size();
  if (!has_references(n)) {
    throw SimulationError("neighbor list: no references for " + std::to_string(n) + " spheres");
  }
  // Maxima: the same whatever the order, so on any number of threads (core/chunks.hpp).
  chunk_max.assign(std::max<std::size_t>(1, chunk_count(n)), {0.0, 0.0});
  for_each_chunk(n, threads, [&](std::size_t chunk, std::size_t begin, std::size_t end) {
    chunk_max[chunk] = largest_displacements(box, particles.position, built_positions_,
                                             chosen_positions_, begin, end);
  });
}

std::array<double, 2> NeighborList::largest_of_chunks(
    const std::vector<std::array<double, 2>>& chunk_max) {
  double list_sq = 0.0, candidate_sq = 0.0;
  for (const auto& m : chunk_max) {
    list_sq = std::max(list_sq, m[0]);
    candidate_sq = std::max(candidate_sq, m[1]);
  }
  return {std::sqrt(list_sq), std::sqrt(candidate_sq)};
}

NeighborList::Staleness NeighborList::staleness_from(
    const Box& box, const std::vector<std::array<double, 2>>& chunk_max) const {
  const std::array<double, 2> largest = largest_of_chunks(chunk_max);
  return staleness_of(box, largest[0], largest[1]);
}

NeighborList::Staleness NeighborList::staleness_of(const Box& box, double list_max,
                                                   double candidate_max) const {
  const Mat3& h = box.h();
  const double list_deformation = (h * built_h_inv_ - Mat3::Identity()).norm();
  const double candidate_deformation = (h * chosen_h_inv_ - Mat3::Identity()).norm();
  Staleness s;
  s.list = 2.0 * list_max + list_deformation * (max_contact_ + skin_) >= skin_;
  s.candidates = 2.0 * candidate_max + candidate_deformation * (max_contact_ + candidate_gap_) >=
                 candidate_gap_;
  return s;
}

bool NeighborList::surely_fresh(const Box& box, double list_bound, double candidate_bound) const {
  // A bound that is not a number (velocities gone to NaN) proves nothing: measure.
  if (!std::isfinite(list_bound) || !std::isfinite(candidate_bound)) return false;
  // Widened by what the measured decision may round differently: the displacements' own
  // round-off and their square roots.
  const double slack = position_round_off(box);
  const double widen = 1.0 + 1e-12;
  const Staleness s =
      staleness_of(box, list_bound * widen + slack, candidate_bound * widen + slack);
  return !s.list && !s.candidates;
}

NeighborList::Snapshot NeighborList::snapshot() const {
  return Snapshot{list_, built_positions_, built_h_inv_, max_contact_, builds_};
}

void NeighborList::restore(Snapshot snapshot, const Box& box, const Particles& particles) {
  const PairList& l = snapshot.list;
  const std::size_t rows = l.rows();
  const bool consistent =
      (l.row_start.empty() ||
       (l.row_start.front() == 0 && l.row_start.back() == l.partner.size())) &&
      l.image.size() == l.partner.size() &&
      (rows == 0 || rows == snapshot.built_positions.size()) &&
      std::is_sorted(l.row_start.begin(), l.row_start.end()) &&
      std::all_of(l.partner.begin(), l.partner.end(),
                  [&](std::uint32_t j) { return j < snapshot.built_positions.size(); }) &&
      std::all_of(l.image.begin(), l.image.end(), [](std::uint8_t c) { return c < image_codes; });
  if (!consistent) {
    throw InputError("neighbor list", std::to_string(l.partner.size()) + " pairs",
                     "inconsistent rows, partners or image codes");
  }
  if (snapshot.built_positions.size() != particles.size()) {
    throw InputError("neighbor list",
                     std::to_string(snapshot.built_positions.size()) + " positions",
                     "does not fit the " + std::to_string(particles.size()) + " particles");
  }
  list_ = std::move(snapshot.list);
  list_.index_owners();
  previous_ = PairList{};
  built_positions_ = std::move(snapshot.built_positions);
  built_h_inv_ = snapshot.built_h_inv;
  max_contact_ = snapshot.max_contact;
  builds_ = snapshot.builds;
  choose_candidates(box, particles);
}

}  // namespace flowarrest
