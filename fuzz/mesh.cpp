// The mesh reader (sim/mesh_file.h): the input is a mesh file, its format chosen by the first
// byte (0 STL, 1 OBJ, 2 COLLADA .dae, by the byte's value modulo 3) and the rest the file's bytes:
// so the COLLADA pre-scan (sim/collada_guard.h), the regular-file guard every file assimp opens
// goes through, and assimp's three readers behind them. A mesh that loads must keep its promise:
// triangles that index its vertices, every vertex finite, at most kMaxMeshTriangles.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz/fuzz_support.h"
#include "sim/mesh_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace trackbench;
  if (size == 0) return 0;
  static const char* const kNames[] = {"mesh.stl", "mesh.obj", "mesh.dae"};
  const std::string& path = fuzz::scratch_file(kNames[data[0] % 3]);
  fuzz::write_file(path, data + 1, size - 1);
  try {
    const auto mesh = load_mesh_file(path);
    const auto broken = [](const char* what) {
      std::fprintf(stderr, "fuzz: load_mesh_file gave a mesh with %s\n", what);
      std::abort();
    };
    if (mesh->triangles.empty() || mesh->triangles.size() > kMaxMeshTriangles) broken("a triangle count out of range");
    for (const auto& t : mesh->triangles)
      for (const std::uint32_t i : t)
        if (i >= mesh->vertices.size()) broken("a triangle past its vertices");
    for (const auto& v : mesh->vertices)
      if (!v.allFinite()) broken("a vertex that is not finite");
  } catch (const ConfigError& e) {
    fuzz::check_message(e);
  }
  return 0;
}
