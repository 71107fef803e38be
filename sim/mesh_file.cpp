#include "sim/mesh_file.h"

#include <assimp/DefaultIOSystem.h>
#include <assimp/IOStream.hpp>
#include <assimp/config.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <utility>

#include "core/error.h"
#include "core/input_file.h"
#include "sim/collada_guard.h"

namespace trackbench {

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// The colour a file gives the material of most of its triangles; nothing for assimp's own
// default material (what an STL or an OBJ without .mtl gets), which is not the file's.
std::optional<Eigen::Vector4f> file_colour(const aiScene& scene, const std::map<unsigned, std::size_t>& per_material) {
  if (per_material.empty()) return std::nullopt;
  const auto most = std::max_element(per_material.begin(), per_material.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  if (most->first >= scene.mNumMaterials) return std::nullopt;
  const aiMaterial& m = *scene.mMaterials[most->first];
  aiString name;
  if (m.Get(AI_MATKEY_NAME, name) == AI_SUCCESS && std::string(name.C_Str()) == AI_DEFAULT_MATERIAL_NAME)
    return std::nullopt;
  aiColor4D c;
  if (m.Get(AI_MATKEY_COLOR_DIFFUSE, c) != AI_SUCCESS) return std::nullopt;
  const Eigen::Vector4f rgba(c.r, c.g, c.b, c.a);
  if (!rgba.allFinite()) return std::nullopt;
  return rgba.cwiseMax(0.0f).cwiseMin(1.0f);
}

// What a file that is there but not a regular file is, for the message.
std::string not_regular(const struct stat& st) {
  if (S_ISFIFO(st.st_mode)) return "a FIFO";
  if (S_ISDIR(st.st_mode)) return "a folder";
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "a device";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  return "not a regular file";
}

// A file assimp reads, opened by GuardedIO below.
class GuardedStream : public Assimp::IOStream {
 public:
  GuardedStream(std::FILE* file, std::size_t size) : file_(file), size_(size) {}
  ~GuardedStream() override { std::fclose(file_); }
  GuardedStream(const GuardedStream&) = delete;
  GuardedStream& operator=(const GuardedStream&) = delete;
  size_t Read(void* buffer, size_t size, size_t count) override { return std::fread(buffer, size, count, file_); }
  size_t Write(const void*, size_t, size_t) override { return 0; }
  aiReturn Seek(size_t offset, aiOrigin origin) override {
    const int whence = origin == aiOrigin_SET ? SEEK_SET : origin == aiOrigin_CUR ? SEEK_CUR : SEEK_END;
    return std::fseek(file_, static_cast<long>(offset), whence) == 0 ? aiReturn_SUCCESS : aiReturn_FAILURE;
  }
  size_t Tell() const override {
    const long at = std::ftell(file_);
    return at < 0 ? 0 : static_cast<size_t>(at);
  }
  size_t FileSize() const override { return size_; }
  void Flush() override {}

 private:
  std::FILE* file_;
  std::size_t size_;
};

// Every file assimp opens (the mesh, and what it names: an OBJ's mtllib) goes through here: a
// regular file of at most kMaxMeshFileBytes, opened without blocking (a FIFO would wait for a
// writer forever) and checked on the open descriptor, so that it cannot be swapped in between.
// A refused file is kept to be said after assimp has given up on it (the OBJ reader goes on
// without its materials).
class GuardedIO : public Assimp::DefaultIOSystem {
 public:
  explicit GuardedIO(std::string mesh_path) : mesh_path_(std::move(mesh_path)) {}
  std::string refused;  // the first refusal, for ConfigError

  // By its status alone: DefaultIOSystem opens the file to see whether it is there.
  bool Exists(const char* path) const override {
    struct stat st {};
    return ::stat(path, &st) == 0;
  }

  Assimp::IOStream* Open(const char* path, const char* mode) override {
    if (!mode || std::strpbrk(mode, "wa+")) return refuse(path, "is opened to be written");
    const int fd = ::open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return nullptr;  // not there: assimp says so, or the OBJ reader goes on without it
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      const int error = errno;
      ::close(fd);
      return refuse(path, std::string("cannot be read (") + std::strerror(error) + ")");
    }
    if (!S_ISREG(st.st_mode)) {
      ::close(fd);
      return refuse(path, "is " + not_regular(st) + ", not a regular file");
    }
    if (static_cast<std::uintmax_t>(st.st_size) > kMaxMeshFileBytes) {
      ::close(fd);
      return refuse(path, "is " + std::to_string(st.st_size) + " bytes, larger than a mesh file may be (at most " +
                              bytes_text(kMaxMeshFileBytes) + "; docs/outputs.md, Limits)");
    }
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    if (path != mesh_path_) {
      // A file the mesh names (an OBJ's material library) is text: assimp 5.2's MTL reader runs
      // through memory it does not own on a binary one (found by the mesh fuzz target).
      std::string head(static_cast<std::size_t>(st.st_size), '\0');
      const ssize_t got = ::read(fd, head.data(), head.size());
      for (ssize_t i = 0; i < got; ++i) {
        const auto c = static_cast<unsigned char>(head[static_cast<std::size_t>(i)]);
        if (c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f' && c != '\v') {
          ::close(fd);
          return refuse(path, "is not a text file (byte " + std::to_string(c) + " at offset " + std::to_string(i) +
                                  "): a material library is text");
        }
      }
      ::lseek(fd, 0, SEEK_SET);
    }
    std::FILE* file = ::fdopen(fd, "rb");
    if (!file) {
      ::close(fd);
      return nullptr;
    }
    return new GuardedStream(file, static_cast<std::size_t>(st.st_size));
  }

 private:
  // "MESH: is a FIFO, ...", or for a file the mesh names "names FILE, which is a FIFO, ...".
  Assimp::IOStream* refuse(const char* path, const std::string& why) {
    if (refused.empty())
      refused = path == mesh_path_ ? mesh_path_ + ": " + why : "names " + std::string(path) + ", which " + why;
    return nullptr;
  }
  std::string mesh_path_;
};

}  // namespace

std::shared_ptr<const TriangleMesh> load_mesh_file(const std::string& path) {
  // The format is judged by the name the system opens, which ends at a NUL.
  if (path.find('\0') != std::string::npos) throw ConfigError("a mesh file name cannot hold a NUL byte");
  const std::string ext = lower_extension(path);
  if (ext != ".stl" && ext != ".obj" && ext != ".dae")
    throw ConfigError("mesh format '" + ext + "' is not supported (STL, OBJ or COLLADA .dae)");
  // A FIFO, a device or a folder is refused by what it is (read_input_file would call it "no such
  // file"; a FIFO read would wait for a writer).
  if (struct stat st {}; ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw ConfigError(path + ": is " + not_regular(st) + ", not a regular file");
  // Size and readability first, with the messages every input file of trackbench gives; assimp
  // then reads the file by name, so that an OBJ finds its .mtl beside it.
  const std::string text = read_input_file(path, kMaxMeshFileBytes, "a mesh file");
  if (ext == ".dae") {
    // assimp reads a zip archive named .dae as a .zae, the COLLADA file inside it unseen here.
    if (text.rfind("PK\x03\x04", 0) == 0)
      throw ConfigError("a zip archive (a zipped COLLADA .zae is not supported: unzip it)");
    check_collada_text(text);
  }

  Assimp::Importer importer;
  auto* io = new GuardedIO(path);  // the importer owns it
  importer.SetIOHandler(io);
  // RViz drops the rotation assimp adds for <up_axis> Z_UP (assimp's own convention is Y up) and
  // keeps the <unit> scale, and published meshes are made to look right there: do the same
  // (docs/physics.md, Meshes).
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // Points and lines go to their own meshes (skipped below); polygons become triangles.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const auto unreadable = [&importer] {
    std::string why = importer.GetErrorString();
    return ConfigError("not a mesh assimp can read: " + (why.empty() ? std::string("no scene") : why));
  };
  const aiScene* scene = importer.ReadFile(path, 0);
  if (!io->refused.empty()) throw ConfigError(io->refused);
  if (!scene || !scene->mRootNode) throw unreadable();
  // A file of no faces (an STL of only "solid ... endsolid") is said as such, before the
  // validation step would call it "a mesh that contains no vertices".
  std::size_t faces = 0;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) faces += scene->mMeshes[i] ? scene->mMeshes[i]->mNumFaces : 0;
  if (faces == 0) throw ConfigError("has no triangles");
  scene = importer.ApplyPostProcessing(aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                                       aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode) throw unreadable();

  auto mesh = std::make_shared<TriangleMesh>();
  std::map<unsigned, std::size_t> triangles_per_material;
  // Depth-first through the node tree with each node's transform to the root; the tree is
  // bounded like the URDF's, a corrupt file must not overflow the stack.
  struct Pending {
    const aiNode* node;
    aiMatrix4x4 to_root;
    int depth;
  };
  std::vector<Pending> stack{{scene->mRootNode, scene->mRootNode->mTransformation, 0}};
  while (!stack.empty()) {
    const Pending p = stack.back();
    stack.pop_back();
    if (p.depth > 256) throw ConfigError("its node tree is deeper than 256");
    for (unsigned i = 0; i < p.node->mNumMeshes; ++i) {
      if (p.node->mMeshes[i] >= scene->mNumMeshes) continue;
      const aiMesh& m = *scene->mMeshes[p.node->mMeshes[i]];
      if (!(m.mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
      const auto base = static_cast<std::uint32_t>(mesh->vertices.size());
      for (unsigned v = 0; v < m.mNumVertices; ++v) {
        const aiVector3D q = p.to_root * m.mVertices[v];
        mesh->vertices.emplace_back(q.x, q.y, q.z);
        if (!mesh->vertices.back().allFinite()) throw ConfigError("a vertex is not a finite number");
      }
      for (unsigned f = 0; f < m.mNumFaces; ++f) {
        const aiFace& face = m.mFaces[f];
        if (face.mNumIndices != 3) continue;
        if (face.mIndices[0] >= m.mNumVertices || face.mIndices[1] >= m.mNumVertices ||
            face.mIndices[2] >= m.mNumVertices)
          continue;
        mesh->triangles.push_back({base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
        ++triangles_per_material[m.mMaterialIndex];
        if (mesh->triangles.size() > kMaxMeshTriangles)
          throw ConfigError("more than " + std::to_string(kMaxMeshTriangles) +
                            " triangles (docs/outputs.md, Limits; a coarser mesh, or a box or cylinder, will do)");
      }
    }
    for (unsigned c = 0; c < p.node->mNumChildren; ++c) {
      const aiNode* child = p.node->mChildren[c];
      stack.push_back({child, p.to_root * child->mTransformation, p.depth + 1});
    }
  }
  if (mesh->triangles.empty()) throw ConfigError("has no triangles");
  mesh->diffuse_rgba = file_colour(*scene, triangles_per_material);
  return mesh;
}

}  // namespace trackbench
