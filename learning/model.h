// A trained NNQL model and its file format (docs/MODELS.md).
//
// Promise: save_model() writes, atomically (temporary file + rename), a little-endian
// file: "AMMMODEL" | u32 version | u64 scenario hash | method | state kind | ICS mode |
// NNQL and RRF parameters [| version 2: u32 ground feature, f64 ground range] | place classes (vpr's own checksummed
// bytes, or none) | per memory engine (actions x the ground feature's values, learning/nnql.h): item count, then
// (state, q) per item in id order | u64 FNV-1a of every byte before it. load_model() checks magic, version, checksum
// and the scenario hash before it builds anything, and reports any defect as one ModelError naming the file; a loaded
// model equals the saved one (same bytes when saved again). A model is data from outside: every parameter is
// range-checked (the scenario loader's ranges), every q value must be finite, and with a ModelExpectation the method,
// state kind, ICS mode, action count, NNQL parameters and RRF top must be the ones the scenario asks for.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "core/error.h"
#include "learning/nnql.h"
#include "perception/ics.h"
#include "vpr/kmeans_recognizer.h"
#include "vpr/place_classes.h"

namespace amm {

struct ModelError : InputError {
  using InputError::InputError;
};

// Version 2 adds the NNQL ground feature (written only when it is not none; a version 1
// file is a model without one, and a model without one is still written as version 1).
inline constexpr std::uint32_t kModelFormatVersion = 2;

struct NnqlModel {
  std::string method;
  IcsMode ics = IcsMode::AxisOrigin;
  std::unique_ptr<KMeansPlaceRecognizer> recognizer;  // null for code states
  std::unique_ptr<NnqlPlanner> planner;
};

// What the scenario asks of a model; a loaded model that differs is a ModelError.
// Besides the fields that must be equal: the place classes must be of vpr.engine and at
// most vpr.classes (fewer when there were fewer distinct descriptors), and the memories
// hold at most max_items items (each training step adds at most one; 0: no bound), which
// with the rest bounds the file's size before it is read.
struct ModelExpectation {
  std::string method;
  StateKind kind = StateKind::Rrf;
  IcsMode ics = IcsMode::AxisOrigin;
  int actions = 0;
  NnqlDef nnql;
  RrfDef rrf;
  PlaceClassesDef vpr;
  std::uint64_t max_items = 0;
};
// The largest model file `e` allows (0: no bound).
std::uint64_t max_model_bytes(const ModelExpectation& e);

std::string serialize_model(const NnqlModel& model, std::uint64_t scenario_hash);
NnqlModel deserialize_model(std::string_view bytes, const std::string& name, std::uint64_t scenario_hash,
                            const ModelExpectation* expect = nullptr);
void save_model(const std::string& path, const NnqlModel& model, std::uint64_t scenario_hash);
// A file that cannot be read at all is the IoError of read_file() (core/atomic_file.h);
// a defect of its bytes is a ModelError naming the file. The header (magic, version,
// scenario hash) and the size are checked before the file is read whole.
NnqlModel load_model(const std::string& path, std::uint64_t scenario_hash, const ModelExpectation* expect = nullptr);

}  // namespace amm
