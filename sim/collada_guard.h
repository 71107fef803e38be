// Bounds on a COLLADA file's structure, checked on its text before assimp reads it.
//
// assimp builds the whole node tree of a COLLADA file, recursively and with every <instance_node>
// expanded, before trackbench sees a node of it: a node that instances itself, nodes nested some
// thousands deep, or a few kB of nodes that each instance ten of the next (10^8 nodes) crash it
// or take minutes and gigabytes. This pre-scan reads the file with expat (a streaming parser: no
// recursion, however deep the file) and refuses such a file with one line; it does not read the
// meshes, assimp does that once the file is known to be bounded.
#pragma once

#include <cstdint>
#include <string>

namespace trackbench {

// Limits (docs/outputs.md, Limits). kMaxColladaNodeDepth is the depth sim/mesh_file.cpp's own
// walk of assimp's tree allows.
inline constexpr int kMaxColladaNodeDepth = 256;           // levels of <node>, instances expanded
inline constexpr int kMaxColladaElementDepth = 512;        // levels of XML elements of any name
inline constexpr std::uint64_t kMaxColladaNodes = 100000;  // nodes of one tree, instances expanded

// Throws ConfigError with the reason alone ("line N: ...") when the text is not well-formed XML,
// has a DOCTYPE (entities; COLLADA files have none), nests <node>s or elements deeper than the
// limits above, has a node that contains itself through <instance_node>s, a node that stands for
// more than kMaxColladaNodes nodes once they are expanded, or a count="" / stride="" larger than
// the file's size (no array of the file can be that long; assimp reserves memory by them).
void check_collada_text(const std::string& text);

}  // namespace trackbench
