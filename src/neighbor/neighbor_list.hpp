// Cell list + Verlet list with a skin, owned by the simulation and shared by everything that
// needs pairs. Positions are wrapped into the cell at each build, and the list is rebuilt when
// the spheres' non-affine displacements or the cell's deformation since the last build could
// have brought an unlisted pair into contact.
//
// Inside the list, the contact candidates (neighbor/candidate_pairs.hpp): the listed pairs within
// a smaller gap, which the force loop tests. They are chosen again, from the list, when
// displacements since their choice could have closed that gap, by the same rule as the list's.
// The list's own rebuilds do not depend on the candidates, nor do the forces, so the candidate
// gap is a pure speed setting and checkpoints need not store the candidates.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "box/box.hpp"
#include "neighbor/candidate_pairs.hpp"
#include "neighbor/displacement_probe.hpp"
#include "neighbor/pair_list.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

class NeighborList {
 public:
  // Pairs are listed when their surfaces are closer than skin, and are contact candidates when
  // closer than candidate_gap (a gap larger than the skin is taken as the skin).
  explicit NeighborList(double skin, double candidate_gap = default_candidate_gap);
  static constexpr double default_candidate_gap = 0.005;

  double skin() const { return skin_; }
  double candidate_gap() const { return candidate_gap_; }
  const PairList& pairs() const { return list_; }
  const CandidatePairs& candidates() const { return candidates_; }
  std::uint64_t candidate_choices() const { return candidate_choices_; }
  // The list as it was before the last build, for carrying contact histories over.
  const PairList& previous_pairs() const { return previous_; }
  std::uint64_t builds() const { return builds_; }

  // Wraps the positions into the cell (updating the image counters), lists all pairs whose
  // surfaces are within the skin and chooses the candidates among them. Throws SimulationError
  // if the cell is thinner than twice the list cutoff (a sphere would meet two images of the same
  // neighbour).
  void build(const Box& box, Particles& particles);
  // Chooses the candidates again from the list as it is, at the present positions, on `threads`
  // threads (the same candidates on any number).
  void choose_candidates(const Box& box, const Particles& particles, int threads = 1);

  // What is out of date, found in one pass over the particles. With A = H H_build^-1 and the
  // non-affine displacements u_i = r_i - A r_i(build), a pair that was farther than c + gap at
  // the build now has |r| >= (1 - |A - I|)(c + gap) - 2 max|u|, so it cannot touch while
  // 2 max|u| + |A - I| (c + gap) < gap, with c the largest contact distance: `list` uses this
  // with the skin and the last build, `candidates` with the candidate gap and their last choice.
  // (A pair never listed cannot touch while the list is valid, so candidates chosen from a valid
  // list need no more.)
  struct Staleness {
    bool list = false;
    bool candidates = false;
  };
  Staleness staleness(const Box& box, const Particles& particles, int threads = 1) const;
  // The same in two parts: the largest squared displacements of each chunk of spheres from the
  // build and from the choice (neighbor/displacement_probe.hpp), then the decision. A drift
  // given probe() measures the same maxima, bitwise, while it moves the spheres, so that
  // staleness_from() of its maxima is staleness() after it without the pass. Both need the
  // references: a list built for `particles` spheres (has_references(); else
  // displacement_maxima() throws SimulationError); `chunk_max` receives the maxima.
  bool has_references(std::size_t particles) const;
  void displacement_maxima(const Box& box, const Particles& particles, int threads,
                           std::vector<std::array<double, 2>>& chunk_max) const;
  DisplacementProbe probe(std::vector<std::array<double, 2>>& chunk_max) const;
  Staleness staleness_from(const Box& box,
                           const std::vector<std::array<double, 2>>& chunk_max) const;
  // The largest displacements (not squared) since the build and since the choice, of a probe's
  // per-chunk maxima.
  static std::array<double, 2> largest_of_chunks(
      const std::vector<std::array<double, 2>>& chunk_max);
  // The decision from the largest displacements (not squared) since the build and the choice.
  Staleness staleness_of(const Box& box, double list_max, double candidate_max) const;
  // Whether displacements of at most these bounds (neighbor/displacement_bounds.hpp) would leave
  // the list and the candidates fresh, with room for the round-off of a measurement: then the
  // measured decision is "fresh" too.
  bool surely_fresh(const Box& box, double list_bound, double candidate_bound) const;
  bool needs_rebuild(const Box& box, const Particles& particles) const {
    return staleness(box, particles).list;
  }

  // Everything the list's future depends on, for checkpoints (run/checkpoint.hpp): the pairs of
  // the last build and the fractional positions and cell it was built at. restore() of a
  // snapshot() gives a list that decides and builds exactly as the original would have (its
  // candidates are chosen afresh, which changes when they are chosen again but no result).
  struct Snapshot {
    PairList list;
    std::vector<Vec3> built_positions;  // fractional, at the last build
    Mat3 built_h_inv = Mat3::Identity();
    double max_contact = 0.0;
    std::uint64_t builds = 0;
  };
  Snapshot snapshot() const;
  // Throws InputError if the snapshot is inconsistent (row count, partners, image codes). The
  // candidates are chosen afresh from the restored list at the given state.
  void restore(Snapshot snapshot, const Box& box, const Particles& particles);

 private:
  void build_binned(const Box& box, const Particles& particles, const IVec3& bins);
  void build_all_pairs(const Box& box, const Particles& particles);

  double skin_;
  double candidate_gap_;
  double max_contact_ = 0.0;  // largest R_i + R_j
  PairList list_;
  PairList previous_;
  std::vector<Vec3> built_positions_;
  Mat3 built_h_inv_ = Mat3::Identity();
  std::uint64_t builds_ = 0;
  CandidatePairs candidates_;
  std::vector<Vec3> chosen_positions_;  // fractional, at the last choice of the candidates
  Mat3 chosen_h_inv_ = Mat3::Identity();
  std::uint64_t candidate_choices_ = 0;
  // Scratch for the binning, kept to avoid reallocating at every build.
  std::vector<std::uint32_t> bin_of_;
  std::vector<std::uint32_t> bin_start_;
  std::vector<std::uint32_t> bin_members_;
};

}  // namespace flowarrest
