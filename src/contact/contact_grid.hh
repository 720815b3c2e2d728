// Broad-phase contact detection (METHOD.md Sec. 5): candidate pairs of
// triangles whose bounding boxes, each inflated by buffer/2 (Verlet skin),
// overlap. A hashed uniform cell grid makes a search O(N) in time and memory
// (N = active triangles), as Munjiza's NBS does, and a search is needed only
// once some node has moved more than buffer/2 since the last one: until then
// no pair outside the list can have come into contact (each unbuffered box
// stays inside its buffered build-time box).
//
// Only triangles flagged active (on a free surface, as the caller decides,
// METHOD Sec. 5) take part. The active set and the exclusion
// list are applied at build time: when a joint breaks, update them and
// build() again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

namespace fdem::contact {

class ContactGrid {
 public:
  using Pair = std::pair<int, int>;  // triangle indices, first < second
  // Returns true for a pair (i < j) that must not be reported, e.g. glued by
  // an intact joint.
  using ExcludeCallback = std::function<bool(int, int)>;

  // Pairs never reported (any order and duplicates allowed; stored
  // normalised to i < j, sorted, unique). Replaces the previous list.
  void set_excluded_pairs(std::vector<Pair> pairs);
  void set_exclude_callback(ExcludeCallback callback) { exclude_ = std::move(callback); }

  // xy: node coordinates, 2 per node; tri_nodes: 3 node indices per
  // triangle; active: one flag per triangle, null = all active; buffer >= 0:
  // total skin, each box grows by buffer/2 on every side. Throws
  // std::invalid_argument on a negative buffer or a non-finite coordinate.
  void build(const double* xy, const int* tri_nodes, int n_tri, const unsigned char* active, double buffer);

  // True if never built or if any node of an active triangle has moved more
  // than buffer/2 (Euclidean) since the last build.
  bool needs_rebuild(const double* xy) const;

  // Candidate pairs, sorted lexicographically (deterministic).
  const std::vector<Pair>& pairs() const { return pairs_; }

  double buffer() const { return buffer_; }
  double cell_size() const { return cell_size_; }
  std::size_t n_cells() const { return n_cells_; }
  std::size_t n_cell_entries() const { return cell_tris_.size(); }  // memory ~ O(N)

 private:
  struct Box {
    double xmin, ymin, xmax, ymax;
  };
  struct Slot {  // open-addressing hash table slot: cell (ix, iy) -> id
    std::int64_t ix, iy;
    int id;  // -1 = empty
  };

  std::int64_t cell_of(double v, double origin) const;
  int find_or_insert(std::int64_t ix, std::int64_t iy);

  double buffer_ = 0.0;
  double cell_size_ = 0.0;
  double origin_x_ = 0.0, origin_y_ = 0.0;
  bool built_ = false;
  std::size_t n_cells_ = 0;

  std::vector<int> tris_;  // active triangle indices, ascending
  std::vector<Box> boxes_;  // buffered boxes, parallel to tris_
  std::vector<int> watched_nodes_;  // nodes of active triangles, ascending
  std::vector<double> reference_xy_;  // their coordinates at the last build

  std::vector<Slot> table_;
  std::vector<std::int64_t> cell_ix_, cell_iy_;  // coordinates of cell id
  std::vector<int> cell_start_;  // CSR over cells
  std::vector<int> cell_tris_;  // positions in tris_, ascending per cell

  std::vector<Pair> excluded_;
  ExcludeCallback exclude_;
  std::vector<Pair> pairs_;
};

}  // namespace fdem::contact
