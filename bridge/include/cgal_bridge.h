// The C++ side of the CGAL bridge, as seen by the cxx-generated shim.
//
// This header deliberately includes no CGAL header: the shim translation unit that cxx
// generates includes it, and stays cheap to compile. All CGAL code lives in
// cpp/cgal_bridge.cc (one translation unit).
#pragma once

#include <cstddef>
#include <cstdint>

#include "rust/cxx.h"

namespace cgal_bridge {

struct CellsOut;

std::int32_t orientation(double ax, double ay, double bx, double by, double cx, double cy);
std::int32_t locate(double px, double py, rust::Slice<const double> polygon);
void locate_many(rust::Slice<const double> points, rust::Slice<const double> polygon,
                 rust::Slice<std::int32_t> out);
bool is_simple(rust::Slice<const double> polygon);
double signed_area(rust::Slice<const double> polygon);
CellsOut clipped_voronoi(rust::Slice<const double> seeds, rust::Slice<const double> outline);

}  // namespace cgal_bridge
