// `gtbench reconstruct`: a cloud (typically assembled, with or without
// normals) to a closed triangle mesh by screened Poisson reconstruction,
// written as binary PLY. Conventions of the other cloud commands: one JSON
// object on stdout, exit 2 for a bad flag or value (nothing read or
// written), 3 for rejected input (nothing written: the mesh is written last).
//   gtbench reconstruct --cloud FILE --out MESH.ply [--depth N] [--point-weight W]
//       [--samples-per-node S] [--normals-k K] [--viewpoint x,y,z] [--voxel V]
//       [--threads N] --json
#pragma once

#include <iosfwd>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#include "services/registration/surface.h"

namespace gtbench::registration {

struct ReconstructOptions {
  std::string cloud_path;  // --cloud (PCD, PLY, CSV, VTK, .3d)
  std::string out_path;    // --out, .ply
  double voxel_m = 0;      // --voxel: grid before reconstructing, 0: none
  PoissonOptions poisson;  // --depth --point-weight --samples-per-node --normals-k
                           // --viewpoint --threads
};

// The usage checks, before any file is read: INVALID_ARGUMENT naming the flag.
absl::Status ValidateReconstructOptions(const ReconstructOptions& options);

// Validates, reads, reconstructs, writes --out last and returns the JSON
// object (contract in services/registration/README.md).
absl::StatusOr<std::string> RunReconstruct(const ReconstructOptions& options);

// argv[0] is the command name ("reconstruct"); parses the flags, prints the
// JSON to `out` or "gtbench reconstruct: <message>" to `err`, returns the
// exit code.
int RunReconstructCommandLine(int argc, const char* const* argv, std::ostream& out,
                              std::ostream& err);

}  // namespace gtbench::registration
