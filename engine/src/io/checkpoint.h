// HDF5 checkpoints: one file holds everything a run needs to continue bit for bit (the scene, the
// simulation state, the gradients that breaks changed) and proves its own integrity (a CRC-32 per
// dataset and a whole-file trailer written last). The layout is specified in checkpoint_format.md;
// only this layer includes HDF5.
//
// Crash safety of write_checkpoint_file: the HDF5 file is built in memory, its image written as
// PATH.tmp and closed, sealed with the trailer, fsynced, renamed to PATH and the folder fsynced. A crash at any point
// leaves either no PATH (and a stale PATH.tmp, which readers ignore) or a complete one.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "model/model.h"
#include "pdsfem/status.h"
#include "state/state.h"

namespace pdsfem::io {

// 2: energy_history gained break_loss; 3: stage times by name; 4: damping_loss, the damping state
inline constexpr int kCheckpointFormatVersion = 4;

// Identity of the mesh a state belongs to: the mesh is rebuilt from the scene on resume and must
// come out the same, byte for byte.
struct MeshDigest {
  std::int64_t nodes = 0, tets = 0, edges = 0;
  std::array<std::uint32_t, 4> crc32 = {0, 0, 0, 0};  // of the raw bytes of x, y, z, tets
  bool operator==(const MeshDigest&) const = default;
};
MeshDigest mesh_digest(const Mesh& mesh, std::int64_t edges);

// Gradients of the tets that breaks have changed, copied verbatim: restoring them gives the same
// model.grad bits as the uninterrupted run, whatever order the breaks happened in.
struct GradPatch {
  std::vector<std::int64_t> tets;        // ascending schedule-order tet ids
  std::vector<model::TetGradient> grad;  // grad of each
};
// Every tet around a broken boundary (state.broken != 0).
GradPatch grad_patch(const model::Model& m, const std::vector<std::uint8_t>& broken);

// Wall-clock accounts carried across segments of a run (informational, never state).
struct WallAccounts {
  double run_seconds = 0;
  // Seconds per stage, by the stage's name ("forces", "fracture", ...), in the order written. A
  // name is a key, not a position, so adding or reordering stages cannot shift one into another.
  std::vector<std::pair<std::string, double>> stage_seconds;
};

// Everything in a checkpoint but the state.
struct CheckpointMeta {
  int format_version = kCheckpointFormatVersion;
  std::string engine_version;
  std::string scene_json;  // canonical_scene_text of the scene as run
  double dt = 0;           // s, the run's time step (rederived on resume and compared)
  MeshDigest mesh;
  GradPatch grad;
  WallAccounts wall;
};

struct Checkpoint {
  CheckpointMeta meta;
  sim::State state;
};

// Test-only fault injection (checkpoint_format.md): the N of PDSFEM_FAULT = "STAGE" or "STAGE:N" when it
// names `stage` (1 when it gives no N), else -1.
std::int64_t fault_number(const char* stage);

// Writes `meta` and `state` to `path` crash-safely (see above). Reads PDSFEM_FAULT (tests only): "STAGE" or
// "STAGE:N" makes the N-th write of this process (default 1) _exit(86) at that stage; stages are
// after_create, after_data, after_close, after_trailer, after_fsync, after_rename.
Status write_checkpoint_file(const std::string& path, const CheckpointMeta& meta, const sim::State& state);
// Reads and verifies a checkpoint: trailer, whole-file CRC, format and version, every dataset's
// size and CRC. kCorrupt names the first check that failed; kUnsupported an unknown format version.
Result<Checkpoint> read_checkpoint_file(const std::string& path);

// Checkpoint files of a run folder.
std::string checkpoint_file_name(std::int64_t step);  // "ckpt-<step>.h5"
struct CheckpointListing {
  std::vector<std::pair<std::int64_t, std::string>> files;  // (step, path), newest first
  std::vector<std::string> partial;                         // *.h5.tmp left by an interrupted write
};
CheckpointListing list_checkpoints(const std::string& dir);
// Removes all but the newest `keep` checkpoints of `dir`.
Status prune_checkpoints(const std::string& dir, int keep);

}  // namespace pdsfem::io

namespace pdsfem::io {

// For fault-injection tests: the byte offset of a dataset's raw data in a checkpoint, and a fresh
// trailer for a file whose body was changed on purpose (so that the per-dataset CRCs are tested
// behind a valid whole-file CRC).
Result<std::int64_t> checkpoint_dataset_offset(const std::string& path, const std::string& dataset);
Status reseal_checkpoint(const std::string& path);

}  // namespace pdsfem::io
