// Cell list + Verlet list with a skin, owned by the simulation and shared by everything that
// needs pairs. Positions are wrapped into the cell at each build, and the list is rebuilt when
// the spheres' non-affine displacements or the cell's deformation since the last build could
// have brought an unlisted pair into contact.
#pragma once

#include <cstdint>

#include "box/box.hpp"
#include "neighbor/pair_list.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

class NeighborList {
 public:
  // Pairs are listed when their surfaces are closer than skin.
  explicit NeighborList(double skin);

  double skin() const { return skin_; }
  const PairList& pairs() const { return list_; }
  // The list as it was before the last build, for carrying contact histories over.
  const PairList& previous_pairs() const { return previous_; }
  std::uint64_t builds() const { return builds_; }

  // Wraps the positions into the cell (updating the image counters) and lists all pairs whose
  // surfaces are within the skin. Throws SimulationError if the cell is thinner than twice the
  // list cutoff (a sphere would meet two images of the same neighbour).
  void build(const Box& box, Particles& particles);

  // Whether a pair that was not listed at the last build could now be touching. With
  // A = H H_build^-1 and the non-affine displacements u_i = r_i - A r_i(build), an unlisted pair
  // had |r0| >= c + skin and now has |r| >= (1 - |A - I|)|r0| - 2 max|u|, so the list stays
  // valid while 2 max|u| + |A - I| (c + skin) < skin, with c the largest contact distance.
  bool needs_rebuild(const Box& box, const Particles& particles) const;

  // Everything the list's future depends on, for checkpoints (io/checkpoint.hpp): the pairs of
  // the last build and the fractional positions and cell it was built at. restore() of a
  // snapshot() gives a list that decides and builds exactly as the original would have.
  struct Snapshot {
    PairList list;
    std::vector<Vec3> built_positions;  // fractional, at the last build
    Mat3 built_h_inv = Mat3::Identity();
    double max_contact = 0.0;
    std::uint64_t builds = 0;
  };
  Snapshot snapshot() const;
  // Throws InputError if the snapshot is inconsistent (row count, partners, image codes).
  void restore(Snapshot snapshot);

 private:
  void build_binned(const Box& box, const Particles& particles, const IVec3& bins);
  void build_all_pairs(const Box& box, const Particles& particles);

  double skin_;
  double max_contact_ = 0.0;  // largest R_i + R_j
  PairList list_;
  PairList previous_;
  std::vector<Vec3> built_positions_;
  Mat3 built_h_inv_ = Mat3::Identity();
  std::uint64_t builds_ = 0;
  // Scratch for the binning, kept to avoid reallocating at every build.
  std::vector<std::uint32_t> bin_of_;
  std::vector<std::uint32_t> bin_start_;
  std::vector<std::uint32_t> bin_members_;
};

}  // namespace flowarrest
