// Hashed uniform cell grid for the contact broad phase (METHOD.md Sec. 5).
#include "contact/contact_grid.hh"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fdem::contact {

namespace {

bool boxes_overlap(double axmin, double aymin, double axmax, double aymax, double bxmin, double bymin,
                   double bxmax, double bymax) {
  return axmin <= bxmax && bxmin <= axmax && aymin <= bymax && bymin <= aymax;
}

std::uint64_t mix(std::int64_t ix, std::int64_t iy) {
  // splitmix64 finaliser over both coordinates: cells of a compact region
  // spread evenly over the table.
  std::uint64_t h = static_cast<std::uint64_t>(ix) * 0x9E3779B97F4A7C15ull ^
                    (static_cast<std::uint64_t>(iy) + 0x632BE59BD9B4E019ull);
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 31;
  return h;
}

// Stable counting sort of pairs by one key in [0, n): two passes (second
// then first) give lexicographic order in O(P + n).
template <class Key>
void counting_sort(std::vector<ContactGrid::Pair>& v, int n, Key key) {
  std::vector<int> start(static_cast<std::size_t>(n) + 1, 0);
  for (const auto& p : v) ++start[key(p) + 1];
  for (int i = 0; i < n; ++i) start[i + 1] += start[i];
  std::vector<ContactGrid::Pair> out(v.size());
  for (const auto& p : v) out[start[key(p)]++] = p;
  v.swap(out);
}

}  // namespace

void ContactGrid::set_excluded_pairs(std::vector<Pair> pairs) {
  for (auto& p : pairs)
    if (p.first > p.second) std::swap(p.first, p.second);
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  excluded_ = std::move(pairs);
}

std::int64_t ContactGrid::cell_of(double v, double origin) const {
  // floor is monotone, so a point shared by two boxes lies in a cell that
  // both boxes' cell ranges contain.
  return static_cast<std::int64_t>(std::floor((v - origin) / cell_size_));
}

int ContactGrid::find_or_insert(std::int64_t ix, std::int64_t iy) {
  const std::size_t mask = table_.size() - 1;
  for (std::size_t s = mix(ix, iy) & mask;; s = (s + 1) & mask) {
    Slot& slot = table_[s];
    if (slot.id < 0) {
      slot = {ix, iy, static_cast<int>(n_cells_)};
      cell_ix_.push_back(ix);
      cell_iy_.push_back(iy);
      return static_cast<int>(n_cells_++);
    }
    if (slot.ix == ix && slot.iy == iy) return slot.id;
  }
}

void ContactGrid::build(const double* xy, const int* tri_nodes, int n_tri, const unsigned char* active,
                        double buffer) {
  if (!(buffer >= 0.0)) throw std::invalid_argument("ContactGrid::build: buffer must be >= 0");
  buffer_ = buffer;
  const double half = 0.5 * buffer;

  // Active triangles, their buffered boxes, the nodes to watch.
  tris_.clear();
  boxes_.clear();
  int max_node = -1;
  for (int t = 0; t < n_tri; ++t) {
    if (active && !active[t]) continue;
    const int* nd = tri_nodes + 3 * t;
    Box b{xy[2 * nd[0]], xy[2 * nd[0] + 1], xy[2 * nd[0]], xy[2 * nd[0] + 1]};
    for (int k = 1; k < 3; ++k) {
      b.xmin = std::min(b.xmin, xy[2 * nd[k]]);
      b.xmax = std::max(b.xmax, xy[2 * nd[k]]);
      b.ymin = std::min(b.ymin, xy[2 * nd[k] + 1]);
      b.ymax = std::max(b.ymax, xy[2 * nd[k] + 1]);
    }
    if (!std::isfinite(b.xmin + b.xmax + b.ymin + b.ymax))
      throw std::invalid_argument("ContactGrid::build: non-finite node coordinate");
    b.xmin -= half;
    b.ymin -= half;
    b.xmax += half;
    b.ymax += half;
    tris_.push_back(t);
    boxes_.push_back(b);
    max_node = std::max({max_node, nd[0], nd[1], nd[2]});
  }
  std::vector<unsigned char> seen(static_cast<std::size_t>(max_node + 1), 0);
  for (int t : tris_)
    for (int k = 0; k < 3; ++k) seen[tri_nodes[3 * t + k]] = 1;
  watched_nodes_.clear();
  reference_xy_.clear();
  for (int n = 0; n <= max_node; ++n)
    if (seen[n]) {
      watched_nodes_.push_back(n);
      reference_xy_.push_back(xy[2 * n]);
      reference_xy_.push_back(xy[2 * n + 1]);
    }
  built_ = true;
  pairs_.clear();
  n_cells_ = 0;
  cell_tris_.clear();
  const std::size_t n = tris_.size();
  if (n < 2) return;

  // Cell size: the median box extent, so a typical box covers at most 2x2
  // cells; larger boxes (coarse regions, the projectile) enter every cell
  // they cover. Doubled while the entry count is out of proportion to N, so
  // that memory and time stay O(N) for any size distribution.
  std::vector<double> extent(n);
  origin_x_ = boxes_[0].xmin;
  origin_y_ = boxes_[0].ymin;
  for (std::size_t i = 0; i < n; ++i) {
    extent[i] = std::max(boxes_[i].xmax - boxes_[i].xmin, boxes_[i].ymax - boxes_[i].ymin);
    origin_x_ = std::min(origin_x_, boxes_[i].xmin);
    origin_y_ = std::min(origin_y_, boxes_[i].ymin);
  }
  std::nth_element(extent.begin(), extent.begin() + n / 2, extent.end());
  cell_size_ = extent[n / 2];
  if (!(cell_size_ > 0.0)) cell_size_ = *std::max_element(extent.begin(), extent.end());
  if (!(cell_size_ > 0.0)) cell_size_ = 1.0;  // all boxes are points
  // Keep cell indices far inside int64 even for fragments flung far away.
  double span = 0.0;
  for (const Box& b : boxes_) span = std::max({span, b.xmax - origin_x_, b.ymax - origin_y_});
  cell_size_ = std::max(cell_size_, span * 1e-15);
  const double max_entries = 8.0 * static_cast<double>(n) + 1024.0;
  for (;;) {
    double entries = 0.0;
    for (const Box& b : boxes_)
      entries += double(cell_of(b.xmax, origin_x_) - cell_of(b.xmin, origin_x_) + 1) *
                 double(cell_of(b.ymax, origin_y_) - cell_of(b.ymin, origin_y_) + 1);
    if (entries <= max_entries) break;
    cell_size_ *= 2.0;
  }

  // Cells -> triangles (CSR), through a hash table of the occupied cells.
  std::size_t n_entries = 0;
  for (const Box& b : boxes_)
    n_entries += static_cast<std::size_t>((cell_of(b.xmax, origin_x_) - cell_of(b.xmin, origin_x_) + 1) *
                                          (cell_of(b.ymax, origin_y_) - cell_of(b.ymin, origin_y_) + 1));
  std::size_t capacity = 16;
  while (capacity < 2 * n_entries) capacity *= 2;
  table_.assign(capacity, Slot{0, 0, -1});
  cell_ix_.clear();
  cell_iy_.clear();
  std::vector<int> entry_cell;
  entry_cell.reserve(n_entries);
  for (const Box& b : boxes_) {
    const std::int64_t ix0 = cell_of(b.xmin, origin_x_), ix1 = cell_of(b.xmax, origin_x_);
    const std::int64_t iy0 = cell_of(b.ymin, origin_y_), iy1 = cell_of(b.ymax, origin_y_);
    for (std::int64_t ix = ix0; ix <= ix1; ++ix)
      for (std::int64_t iy = iy0; iy <= iy1; ++iy) entry_cell.push_back(find_or_insert(ix, iy));
  }
  cell_start_.assign(n_cells_ + 1, 0);
  for (int c : entry_cell) ++cell_start_[c + 1];
  for (std::size_t c = 0; c < n_cells_; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_tris_.resize(n_entries);
  {
    std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
    std::size_t e = 0;
    for (std::size_t i = 0; i < n; ++i) {  // ascending i: each cell's list is sorted
      const Box& b = boxes_[i];
      const std::int64_t cells = (cell_of(b.xmax, origin_x_) - cell_of(b.xmin, origin_x_) + 1) *
                                 (cell_of(b.ymax, origin_y_) - cell_of(b.ymin, origin_y_) + 1);
      for (std::int64_t k = 0; k < cells; ++k) cell_tris_[fill[entry_cell[e++]]++] = static_cast<int>(i);
    }
  }

  // Pairs within each cell. A pair sharing several cells is reported only in
  // the cell holding the lower-left corner of the two boxes' intersection,
  // which both boxes cover: each pair exactly once, no set needed.
  for (std::size_t c = 0; c < n_cells_; ++c) {
    const int begin = cell_start_[c], end = cell_start_[c + 1];
    for (int p = begin; p < end; ++p) {
      const int a = cell_tris_[p];
      const Box& ba = boxes_[a];
      for (int q = p + 1; q < end; ++q) {
        const int b = cell_tris_[q];
        const Box& bb = boxes_[b];
        if (!boxes_overlap(ba.xmin, ba.ymin, ba.xmax, ba.ymax, bb.xmin, bb.ymin, bb.xmax, bb.ymax)) continue;
        if (cell_of(std::max(ba.xmin, bb.xmin), origin_x_) != cell_ix_[c] ||
            cell_of(std::max(ba.ymin, bb.ymin), origin_y_) != cell_iy_[c])
          continue;
        const int i = tris_[a], j = tris_[b];  // a < b, so i < j
        if (exclude_ && exclude_(i, j)) continue;
        pairs_.emplace_back(i, j);
      }
    }
  }

  // Deterministic order, independent of the hash layout.
  counting_sort(pairs_, n_tri, [](const Pair& p) { return p.second; });
  counting_sort(pairs_, n_tri, [](const Pair& p) { return p.first; });

  // Drop the excluded pairs: merge of two sorted lists.
  if (!excluded_.empty()) {
    std::size_t w = 0, x = 0;
    for (std::size_t r = 0; r < pairs_.size(); ++r) {
      while (x < excluded_.size() && excluded_[x] < pairs_[r]) ++x;
      if (x < excluded_.size() && excluded_[x] == pairs_[r]) continue;
      pairs_[w++] = pairs_[r];
    }
    pairs_.resize(w);
  }
}

bool ContactGrid::needs_rebuild(const double* xy) const {
  if (!built_) return true;
  const double limit2 = 0.25 * buffer_ * buffer_;  // (buffer/2)^2
  for (std::size_t k = 0; k < watched_nodes_.size(); ++k) {
    const int n = watched_nodes_[k];
    const double dx = xy[2 * n] - reference_xy_[2 * k], dy = xy[2 * n + 1] - reference_xy_[2 * k + 1];
    if (!(dx * dx + dy * dy <= limit2)) return true;  // NaN counts as moved
  }
  return false;
}

}  // namespace fdem::contact
