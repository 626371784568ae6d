// The CGAL side of the bridge: the only translation unit that includes CGAL.
//
// Kernels:
//  - IK, Exact_predicates_inexact_constructions_kernel: orientation, point location,
//    simplicity, and the Delaunay triangulation (which only needs predicates);
//  - EK, Exact_predicates_exact_constructions_kernel: the Voronoi cells (bisector half-plane
//    intersections), their exact clipping with the 2D regularized Boolean operations, and the
//    exact areas.
//
// Every double that leaves this file from an exact number is rounded once, to nearest (ties
// to even), by round_nearest().

#include "cgal-bridge/include/cgal_bridge.h"
#include "cgal-bridge/src/ffi.rs.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace cgal_bridge {
namespace {

using IK = CGAL::Exact_predicates_inexact_constructions_kernel;
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using IPoint = IK::Point_2;
using EPoint = EK::Point_2;
using FT = EK::FT;
using ET = CGAL::internal::Exact_field_selector<double>::Type;
using EPolygon = CGAL::Polygon_2<EK>;
using EPolygonWithHoles = CGAL::Polygon_with_holes_2<EK>;

using Vb = CGAL::Triangulation_vertex_base_with_info_2<std::size_t, IK>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_2<IK, Tds>;

// ---------------------------------------------------------------------------------------
// Rounding exact numbers to the nearest double.

// Rounds an exact rational to the nearest double, ties to even. CGAL's to_interval on the
// exact rational types is tight (the two neighbouring doubles, or one double when exact),
// so the nearest one is decided by one exact comparison with the midpoint.
template <class NT>
double round_exact(const NT& x) {
  const std::pair<double, double> iv = CGAL::to_interval(x);
  const double lo = iv.first;
  const double hi = iv.second;
  if (lo == hi) return lo;
  if (!std::isfinite(lo)) return lo;  // below -DBL_MAX
  if (!std::isfinite(hi)) return hi;  // above DBL_MAX
  const NT mid = (NT(lo) + NT(hi)) / NT(2);
  const CGAL::Comparison_result c = CGAL::compare(x, mid);
  if (c == CGAL::SMALLER) return lo;
  if (c == CGAL::LARGER) return hi;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &lo, sizeof bits);
  return (bits & 1u) == 0 ? lo : hi;
}

// Rounds a lazy exact number: the cheap interval first, the exact value only when needed.
double round_nearest(const FT& x) {
  const std::pair<double, double> iv = CGAL::to_interval(x);
  if (iv.first == iv.second) return iv.first;
  return round_exact(CGAL::exact(x));
}

// ---------------------------------------------------------------------------------------
// Point location (winding number on exact orientation).

// 1 inside, 0 boundary, -1 outside, for any closed polygon (simple or not: a non-simple one
// gets the non-zero winding rule). Only edges whose bounding box holds p, or that straddle
// the horizontal line through p, cost an orientation test.
std::int32_t locate_raw(double px, double py, const double* poly, std::size_t n) {
  if (n == 0) return -1;
  const IPoint p(px, py);
  int winding = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1 == n) ? 0 : i + 1;
    const double ax = poly[2 * i], ay = poly[2 * i + 1];
    const double bx = poly[2 * j], by = poly[2 * j + 1];
    const bool in_box = std::min(ax, bx) <= px && px <= std::max(ax, bx) &&
                        std::min(ay, by) <= py && py <= std::max(ay, by);
    const bool up = ay <= py && by > py;
    const bool down = ay > py && by <= py;
    if (!in_box && !up && !down) continue;
    const CGAL::Orientation o = CGAL::orientation(IPoint(ax, ay), IPoint(bx, by), p);
    if (in_box && o == CGAL::COLLINEAR) return 0;
    if (up && o == CGAL::LEFT_TURN) ++winding;
    if (down && o == CGAL::RIGHT_TURN) --winding;
  }
  return winding != 0 ? 1 : -1;
}

// ---------------------------------------------------------------------------------------
// Exact helpers on EK point sequences.

// Removes repeated and collinear consecutive vertices (cyclically), exactly.
void remove_collinear(std::vector<EPoint>& v) {
  if (v.size() < 3) return;
  std::vector<EPoint> out;
  out.reserve(v.size());
  bool changed = true;
  while (changed && v.size() >= 3) {
    changed = false;
    out.clear();
    const std::size_t m = v.size();
    for (std::size_t k = 0; k < m; ++k) {
      const EPoint& prev = out.empty() ? v[m - 1] : out.back();
      const EPoint& next = v[(k + 1) % m];
      if (CGAL::collinear(prev, v[k], next)) {
        changed = true;
        continue;
      }
      out.push_back(v[k]);
    }
    v.swap(out);
  }
}

// Splits a boundary that may touch itself at vertices (a relatively simple polygon) into
// simple cycles; cycles of fewer than 3 vertices (zero-area spikes) are dropped.
std::vector<std::vector<EPoint>> split_at_repeats(const std::vector<EPoint>& boundary) {
  std::vector<std::vector<EPoint>> cycles;
  std::vector<EPoint> stack;
  for (const EPoint& v : boundary) {
    std::size_t k = stack.size();
    for (std::size_t s = 0; s < stack.size(); ++s) {
      if (stack[s] == v) {
        k = s;
        break;
      }
    }
    if (k < stack.size()) {
      std::vector<EPoint> cycle(stack.begin() + static_cast<std::ptrdiff_t>(k), stack.end());
      if (cycle.size() >= 3) cycles.push_back(std::move(cycle));
      stack.resize(k + 1);
    } else {
      stack.push_back(v);
    }
  }
  if (stack.size() >= 3) cycles.push_back(std::move(stack));
  return cycles;
}

// The exact signed area of a point cycle.
FT cycle_area(const std::vector<EPoint>& v) {
  return CGAL::polygon_area_2(v.begin(), v.end(), EK());
}

// A convex CCW polygon whose every edge remembers its supporting line, so that each new
// vertex is built as the meeting point of two of the original lines (a bisector or a box
// side). Successive clipping then never chains constructions: the exact value of every
// vertex is a shallow expression of three seeds, cheap to evaluate exactly.
struct LinedPolygon {
  std::vector<EPoint> pts;        // vertices, CCW
  std::vector<std::size_t> line;  // line[k]: index of the line carrying edge pts[k] -> pts[k+1]
};

EPoint meet(const EK::Line_2& a, const EK::Line_2& b) {
  const auto hit = CGAL::intersection(a, b);
  const EPoint* p = hit ? boost::get<EPoint>(&*hit) : nullptr;
  if (p == nullptr) throw std::runtime_error("cell clipping: two crossing lines did not meet in one point");
  return *p;
}

// Clips `poly` to the closed positive side of lines[cut].
void clip_half_plane(LinedPolygon& poly, const std::vector<EK::Line_2>& lines, std::size_t cut) {
  const EK::Line_2& line = lines[cut];
  const std::size_t m = poly.pts.size();
  std::vector<CGAL::Oriented_side> side(m);
  bool any_negative = false;
  for (std::size_t k = 0; k < m; ++k) {
    side[k] = line.oriented_side(poly.pts[k]);
    any_negative = any_negative || side[k] == CGAL::ON_NEGATIVE_SIDE;
  }
  if (!any_negative) return;
  LinedPolygon out;
  out.pts.reserve(m + 1);
  out.line.reserve(m + 1);
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t l = (k + 1) % m;
    const CGAL::Oriented_side sa = side[k], sb = side[l];
    if (sa != CGAL::ON_NEGATIVE_SIDE) {
      out.pts.push_back(poly.pts[k]);
      // From a vertex on the cut into the cut-away side, the boundary runs along the cut.
      out.line.push_back(sa == CGAL::ON_ORIENTED_BOUNDARY && sb == CGAL::ON_NEGATIVE_SIDE ? cut : poly.line[k]);
    }
    if (sa == CGAL::ON_POSITIVE_SIDE && sb == CGAL::ON_NEGATIVE_SIDE) {
      out.pts.push_back(meet(lines[poly.line[k]], line));
      out.line.push_back(cut);
    } else if (sa == CGAL::ON_NEGATIVE_SIDE && sb == CGAL::ON_POSITIVE_SIDE) {
      out.pts.push_back(meet(lines[poly.line[k]], line));
      out.line.push_back(poly.line[k]);
    }
  }
  poly = std::move(out);
}

// Does any edge of the convex polygon `cell` meet any edge of the outline? Bounding boxes
// (the cell's from its vertices' intervals) skip most exact tests.
bool boundaries_meet(const std::vector<EPoint>& cell, const std::vector<EPoint>& outline,
                     const rust::Slice<const double>& outline_xy) {
  const std::size_t k = cell.size(), m = outline.size();
  std::vector<CGAL::Bbox_2> cell_boxes(k);
  for (std::size_t a = 0; a < k; ++a) cell_boxes[a] = cell[a].bbox() + cell[(a + 1) % k].bbox();
  for (std::size_t b = 0; b < m; ++b) {
    const std::size_t c = (b + 1) % m;
    const CGAL::Bbox_2 ob(std::min(outline_xy[2 * b], outline_xy[2 * c]), std::min(outline_xy[2 * b + 1], outline_xy[2 * c + 1]),
                          std::max(outline_xy[2 * b], outline_xy[2 * c]), std::max(outline_xy[2 * b + 1], outline_xy[2 * c + 1]));
    for (std::size_t a = 0; a < k; ++a) {
      if (!CGAL::do_overlap(cell_boxes[a], ob)) continue;
      if (CGAL::do_intersect(EK::Segment_2(cell[a], cell[(a + 1) % k]), EK::Segment_2(outline[b], outline[c])))
        return true;
    }
  }
  return false;
}

// One clipped piece: its exact vertices (for the neighbour test), rounded vertices, area.
struct Piece {
  std::size_t seed = 0;
  std::vector<EPoint> exact;
  std::vector<double> xy;  // rounded, x then y
  double area = 0.0;
};

bool lower_left_d(double ax, double ay, double bx, double by) {
  if (ay != by) return ay < by;
  return ax < bx;
}

// Rounds the exact cycle to doubles, removes what rounding made repeated or collinear
// (while more than 3 vertices remain), and starts at the lowest-then-leftmost vertex.
std::vector<double> round_cycle(const std::vector<EPoint>& v) {
  std::vector<std::pair<double, double>> d;
  d.reserve(v.size());
  for (const EPoint& p : v) d.emplace_back(round_nearest(p.x()), round_nearest(p.y()));
  // Drop what rounding collapsed or made collinear.
  bool changed = true;
  while (changed && d.size() > 3) {
    changed = false;
    const std::size_t m = d.size();
    for (std::size_t k = 0; k < m && d.size() > 3; ++k) {
      const auto& a = d[(k + m - 1) % m];
      const auto& b = d[k];
      const auto& c = d[(k + 1) % m];
      if (CGAL::orientation(IPoint(a.first, a.second), IPoint(b.first, b.second),
                            IPoint(c.first, c.second)) == CGAL::COLLINEAR) {
        d.erase(d.begin() + static_cast<std::ptrdiff_t>(k));
        changed = true;
        break;
      }
    }
  }
  std::size_t start = 0;
  for (std::size_t k = 1; k < d.size(); ++k) {
    if (lower_left_d(d[k].first, d[k].second, d[start].first, d[start].second)) start = k;
  }
  std::vector<double> xy;
  xy.reserve(2 * d.size());
  for (std::size_t k = 0; k < d.size(); ++k) {
    const auto& q = d[(start + k) % d.size()];
    xy.push_back(q.first);
    xy.push_back(q.second);
  }
  return xy;
}

// Do two pieces (of seeds whose bisector is `line`) share a boundary segment of positive
// length? Their common boundary can only lie on the bisector.
bool share_segment(const Piece& a, const Piece& b, const EK::Line_2& line) {
  struct Seg {
    EPoint lo, hi;
  };
  auto on_line = [&line](const Piece& p) {
    std::vector<Seg> segs;
    const std::size_t m = p.exact.size();
    for (std::size_t k = 0; k < m; ++k) {
      const EPoint& u = p.exact[k];
      const EPoint& w = p.exact[(k + 1) % m];
      if (line.oriented_side(u) != CGAL::ON_ORIENTED_BOUNDARY) continue;
      if (line.oriented_side(w) != CGAL::ON_ORIENTED_BOUNDARY) continue;
      if (CGAL::compare_xy(u, w) == CGAL::SMALLER)
        segs.push_back({u, w});
      else
        segs.push_back({w, u});
    }
    return segs;
  };
  const std::vector<Seg> sa = on_line(a);
  if (sa.empty()) return false;
  const std::vector<Seg> sb = on_line(b);
  for (const Seg& s : sa) {
    for (const Seg& t : sb) {
      // Collinear segments: lexicographic order is the order along the line.
      const EPoint& lo = CGAL::compare_xy(s.lo, t.lo) == CGAL::LARGER ? s.lo : t.lo;
      const EPoint& hi = CGAL::compare_xy(s.hi, t.hi) == CGAL::SMALLER ? s.hi : t.hi;
      if (CGAL::compare_xy(lo, hi) == CGAL::SMALLER) return true;
    }
  }
  return false;
}

// Lexicographic order of two rounded polygons (vertex by vertex, lowest-then-leftmost),
// then by vertex count: a total, deterministic order of the pieces of one seed.
bool piece_less(const Piece& a, const Piece& b) {
  const std::size_t n = std::min(a.xy.size(), b.xy.size()) / 2;
  for (std::size_t k = 0; k < n; ++k) {
    const double ax = a.xy[2 * k], ay = a.xy[2 * k + 1];
    const double bx = b.xy[2 * k], by = b.xy[2 * k + 1];
    if (ax == bx && ay == by) continue;
    return lower_left_d(ax, ay, bx, by);
  }
  if (a.xy.size() != b.xy.size()) return a.xy.size() < b.xy.size();
  return a.area < b.area;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Entry points.

std::int32_t orientation(double ax, double ay, double bx, double by, double cx, double cy) {
  return static_cast<std::int32_t>(CGAL::orientation(IPoint(ax, ay), IPoint(bx, by), IPoint(cx, cy)));
}

std::int32_t locate(double px, double py, rust::Slice<const double> polygon) {
  return locate_raw(px, py, polygon.data(), polygon.size() / 2);
}

void locate_many(rust::Slice<const double> points, rust::Slice<const double> polygon,
                 rust::Slice<std::int32_t> out) {
  const std::size_t n = std::min(points.size() / 2, out.size());
  const double* poly = polygon.data();
  const std::size_t m = polygon.size() / 2;
  for (std::size_t i = 0; i < n; ++i) out[i] = locate_raw(points[2 * i], points[2 * i + 1], poly, m);
}

bool is_simple(rust::Slice<const double> polygon) {
  const std::size_t n = polygon.size() / 2;
  if (n < 3) return false;
  try {
    std::vector<IPoint> v;
    v.reserve(n);
    for (std::size_t i = 0; i < n; ++i) v.emplace_back(polygon[2 * i], polygon[2 * i + 1]);
    // CGAL's sweep does not reject a polygon whose vertices are all collinear (it has no
    // crossing edges, only overlapping ones in some orders); a simple polygon has area.
    bool all_collinear = true;
    for (std::size_t i = 2; i < n && all_collinear; ++i)
      all_collinear = CGAL::orientation(v[0], v[1], v[i]) == CGAL::COLLINEAR;
    if (all_collinear) return false;
    return CGAL::is_simple_2(v.begin(), v.end(), IK());
  } catch (...) {
    return false;
  }
}

double signed_area(rust::Slice<const double> polygon) {
  const std::size_t n = polygon.size() / 2;
  if (n < 3) return 0.0;
  ET twice(0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1 == n) ? 0 : i + 1;
    twice += ET(polygon[2 * i]) * ET(polygon[2 * j + 1]) - ET(polygon[2 * j]) * ET(polygon[2 * i + 1]);
  }
  const ET area = twice / ET(2);
  return round_exact(area);
}

CellsOut clipped_voronoi(rust::Slice<const double> seeds, rust::Slice<const double> outline) {
  const std::size_t n = seeds.size() / 2;
  const std::size_t m = outline.size() / 2;
  if (n == 0) throw std::invalid_argument("no seeds");
  if (m < 3) throw std::invalid_argument("outline has fewer than 3 vertices");

  // Delaunay neighbours (predicates only: the inexact-constructions kernel is exact here).
  std::vector<std::vector<std::size_t>> nbrs(n);
  {
    std::vector<std::pair<IPoint, std::size_t>> pts;
    pts.reserve(n);
    for (std::size_t i = 0; i < n; ++i) pts.emplace_back(IPoint(seeds[2 * i], seeds[2 * i + 1]), i);
    Delaunay dt;
    dt.insert(pts.begin(), pts.end());
    if (dt.number_of_vertices() != n) throw std::invalid_argument("coincident seeds");
    if (dt.dimension() == 2) {
      for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
        const std::size_t a = e->first->vertex(Delaunay::cw(e->second))->info();
        const std::size_t b = e->first->vertex(Delaunay::ccw(e->second))->info();
        nbrs[a].push_back(b);
        nbrs[b].push_back(a);
      }
    } else if (n > 1) {
      // Collinear seeds: the triangulation is 1D, the neighbours are consecutive along the
      // line, and lexicographic order is the order along it.
      std::vector<std::size_t> order(n);
      for (std::size_t i = 0; i < n; ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&pts](std::size_t a, std::size_t b) {
        return CGAL::compare_xy(pts[a].first, pts[b].first) == CGAL::SMALLER;
      });
      for (std::size_t k = 0; k + 1 < n; ++k) {
        nbrs[order[k]].push_back(order[k + 1]);
        nbrs[order[k + 1]].push_back(order[k]);
      }
    }
    for (auto& v : nbrs) {
      std::sort(v.begin(), v.end());
      v.erase(std::unique(v.begin(), v.end()), v.end());
    }
  }

  // The outline, and a box well around it that bounds every cell before clipping.
  std::vector<EPoint> outline_pts;
  outline_pts.reserve(m);
  double xmin = outline[0], xmax = outline[0], ymin = outline[1], ymax = outline[1];
  for (std::size_t i = 0; i < m; ++i) {
    const double x = outline[2 * i], y = outline[2 * i + 1];
    outline_pts.emplace_back(x, y);
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
    ymin = std::min(ymin, y);
    ymax = std::max(ymax, y);
  }
  const EPolygon outline_poly(outline_pts.begin(), outline_pts.end());
  const FT margin = (FT(xmax) - FT(xmin)) + (FT(ymax) - FT(ymin)) + FT(1);
  const FT bx0 = FT(xmin) - margin, bx1 = FT(xmax) + margin;
  const FT by0 = FT(ymin) - margin, by1 = FT(ymax) + margin;
  const std::vector<EPoint> box = {EPoint(bx0, by0), EPoint(bx1, by0), EPoint(bx1, by1), EPoint(bx0, by1)};

  std::vector<EPoint> seed_pts;
  seed_pts.reserve(n);
  for (std::size_t i = 0; i < n; ++i) seed_pts.emplace_back(seeds[2 * i], seeds[2 * i + 1]);

  std::vector<Piece> pieces;
  std::vector<std::size_t> first_piece(n + 1, 0);
  std::vector<EPolygonWithHoles> result;
  std::vector<EK::Line_2> lines;
  for (std::size_t k = 0; k < 4; ++k) lines.emplace_back(box[k], box[(k + 1) % 4]);
  for (std::size_t i = 0; i < n; ++i) {
    first_piece[i] = pieces.size();
    LinedPolygon lp;
    lp.pts = box;
    lp.line = {0, 1, 2, 3};
    lines.erase(lines.begin() + 4, lines.end());
    for (std::size_t j : nbrs[i]) {
      lines.push_back(CGAL::bisector(seed_pts[i], seed_pts[j]));
      clip_half_plane(lp, lines, lines.size() - 1);
    }
    const std::vector<EPoint>& cell = lp.pts;
    if (cell.size() < 3) throw std::runtime_error("a Voronoi cell collapsed (seed " + std::to_string(i) + ")");

    // The Boolean operation, unless the boundaries of cell and outline do not meet: then
    // one holds the other (the cell is not outside: it holds its seed).
    std::vector<std::vector<EPoint>> boundaries;
    if (!boundaries_meet(cell, outline_pts, outline)) {
      if (outline_poly.bounded_side(cell[0]) == CGAL::ON_BOUNDED_SIDE) {
        boundaries.push_back(cell);
      } else {
        boundaries.push_back(outline_pts);
      }
    } else {
      const EPolygon cell_poly(cell.begin(), cell.end());
      result.clear();
      CGAL::intersection(outline_poly, cell_poly, std::back_inserter(result));
      for (const EPolygonWithHoles& pwh : result) {
        if (pwh.number_of_holes() != 0)
          throw std::runtime_error("a clipped cell has a hole (seed " + std::to_string(i) + ")");
        boundaries.emplace_back(pwh.outer_boundary().vertices_begin(), pwh.outer_boundary().vertices_end());
      }
    }
    std::vector<Piece> mine;
    for (const std::vector<EPoint>& boundary : boundaries) {
      for (std::vector<EPoint>& cyc : split_at_repeats(boundary)) {
        remove_collinear(cyc);
        if (cyc.size() < 3) continue;
        const FT area = cycle_area(cyc);
        const CGAL::Sign s = CGAL::sign(area);
        if (s == CGAL::ZERO) continue;
        if (s == CGAL::NEGATIVE)
          throw std::runtime_error("a clipped cell piece is clockwise (seed " + std::to_string(i) + ")");
        Piece p;
        p.seed = i;
        p.area = round_nearest(area);
        p.xy = round_cycle(cyc);
        p.exact = std::move(cyc);
        mine.push_back(std::move(p));
      }
    }
    if (mine.empty()) throw std::runtime_error("seed " + std::to_string(i) + " got an empty cell");
    std::sort(mine.begin(), mine.end(), piece_less);
    for (Piece& p : mine) pieces.push_back(std::move(p));
  }
  first_piece[n] = pieces.size();

  // Neighbours: pieces of Delaunay-neighbour seeds that share a segment of their bisector.
  const std::size_t np = pieces.size();
  std::vector<std::vector<std::size_t>> adj(np);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j : nbrs[i]) {
      if (j <= i) continue;
      const EK::Line_2 line = CGAL::bisector(seed_pts[i], seed_pts[j]);
      for (std::size_t a = first_piece[i]; a < first_piece[i + 1]; ++a) {
        for (std::size_t b = first_piece[j]; b < first_piece[j + 1]; ++b) {
          if (share_segment(pieces[a], pieces[b], line)) {
            adj[a].push_back(b);
            adj[b].push_back(a);
          }
        }
      }
    }
  }

  CellsOut out;
  out.vertex_offsets.push_back(0);
  out.neighbour_offsets.push_back(0);
  for (std::size_t k = 0; k < np; ++k) {
    const Piece& p = pieces[k];
    out.seeds.push_back(p.seed);
    for (double c : p.xy) out.coords.push_back(c);
    out.vertex_offsets.push_back(out.coords.size() / 2);
    out.areas.push_back(p.area);
    std::vector<std::size_t>& a = adj[k];
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
    for (std::size_t q : a) out.neighbours.push_back(q);
    out.neighbour_offsets.push_back(out.neighbours.size());
  }
  return out;
}

}  // namespace cgal_bridge
