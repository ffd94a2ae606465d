// The first hit of one ray (DESIGN §1, §4, §5): clip to the box, walk the octree front to back,
// step cell by cell inside each leaf, and find the first root per cell. Everything runs in cell
// space (scene/grid.h), in float, and is the same code on CPU and GPU. The parts:
//   scene_view.h       SceneView, what a trace reads of the scene, and the box clip
//   cell_walk.h        LeafCellWalker: a leaf's cells in ray order
//   ray_hit.h          RayHit, and the gradient at a hit
//   exact_method.h     ExactMethod<D, C, F>: compose the cell polynomial along the segment (C)
//                      and find its first root (F), the paper's method
//   sampling_method.h  SamplingMethod<D>: the sampling baseline [SH05]/[HSS*05], with its own
//                      trace_first_hit
// This header puts them together and is what callers include.
#pragma once

#include "waveiso/accel/leaf_list.h"
#include "waveiso/math/vec3.h"
#include "waveiso/render/cell_walk.h"
#include "waveiso/render/exact_method.h"
#include "waveiso/render/ray_hit.h"
#include "waveiso/render/sampling_method.h"
#include "waveiso/render/scene_view.h"

namespace waveiso {

// First hit of the ray o + t·d (cell space) for t in [t_start, t_end], with a cell method. The
// ray's leaves come from `leaves` where that list serves it (accel/leaf_list.h), else from its
// own octree walk; the hit is the same either way.
template <class CellMethod>
WAVEISO_HD inline RayHit trace_first_hit(const SceneView& s, Vec3<float> o, Vec3<float> d,
                                         float t_start, float t_end, float iso,
                                         const CellMethod& method, const LeafList* leaves = nullptr) {
  RayHit hit;
  float t_min = t_start, t_max = t_end;
  if (!detail::clip_to_box<CellMethod::kDegree>(s, o, d, t_min, t_max)) return hit;
  const MirroredRay ray(o, d, float(s.tree.domain_cells()));
  traverse_leaves(s.tree, leaves, o, d, t_min, t_max, iso, [&](const int (&leaf)[3], int, float ta, float tb) {
    return detail::for_each_cell(s, ray, leaf, ta, tb, [&](const int (&c)[3], float a, float b) {
      return method.cell(s, c, o, d, a, b, iso, hit);
    });
  });
  if (hit.hit) detail::finish_hit<CellMethod::kDegree>(s, o, d, iso, hit);
  return hit;
}

} // namespace waveiso
