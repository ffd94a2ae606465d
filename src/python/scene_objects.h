// The renderer's scene objects as the Python module holds them (waveiso.Volume,
// waveiso.Renderer), shared by bind_volume.cpp and bind_render.cpp.
//
// A VolumeObject owns its waveiso::Volume through a shared_ptr, so that a Renderer keeps the
// coefficient grid alive by itself (also when Python drops the Volume first) and never needs
// the GIL to reach it.
#pragma once

#include <memory>
#include <string>

#include "../core/octree.h"
#include "../core/volume.h"
#include "../cpu/render.h"

namespace waveiso::python {

// The numpy dtypes a volume may come in (the contract), in this order.
inline constexpr const char* kVolumeDtypes = "uint8, uint16, int16, float32 or float64";

struct VolumeObject {
  std::shared_ptr<const Volume> volume;
  std::string dtype;      // numpy name of the source samples' dtype
  double build_ms = 0.0;  // validation, conversion to float32 and padding
  std::string precision_note; // float64 samples float32 resolves coarsely: the warning, else empty
};

// The octree's leaf size b (cells per leaf and axis) when the caller does not choose one.
inline constexpr int kDefaultLeafCells = Octree::kDefaultLeafCells;

} // namespace waveiso::python
