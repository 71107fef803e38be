#include "sim/collada_guard.h"

#include <expat.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <type_traits>
#include <vector>

#include "core/error.h"

namespace trackbench {

namespace {

// A <node>, or a <visual_scene>: assimp keeps a scene as a node too (the root of its tree), and
// an <instance_node> may name one.
struct SceneNode {
  std::string label;  // "node 'ID'" for messages: its id, else its name
  long line = 0;
  std::vector<std::size_t> children;                    // the <node>s inside it
  std::vector<std::pair<std::string, long>> instances;  // <instance_node url="#X">: X, and its line
};

enum class Open : char { kOther, kScene, kNode, kIndexList, kArray };

struct Scan {
  XML_Parser parser = nullptr;
  std::uint64_t text_bytes = 0;
  std::string error;  // the first problem: parsing stops there
  int node_depth = 0;
  std::vector<Open> elements;       // the open elements, innermost last
  // The open array: the count its count="" says, the items its text held so far, whether the
  // last character read was inside an item, and its tag.
  std::uint64_t array_count = 0, array_items = 0;
  bool in_item = false;
  std::string array_tag;
  std::vector<std::size_t> scopes;  // the open nodes and scenes, innermost last
  std::vector<SceneNode> nodes;
  // Where assimp looks an <instance_node url="#X"> up: first the ids of its library (the <node>s
  // of <library_nodes>, here every node outside a node or scene, and the scenes), then the name
  // or id of any node.
  std::map<std::string, std::set<std::size_t>> library_ids, names_and_ids;

  long line() const { return static_cast<long>(XML_GetCurrentLineNumber(parser)); }
  void fail(const std::string& what) {
    if (error.empty()) error = "line " + std::to_string(line()) + ": " + what;
    XML_StopParser(parser, XML_FALSE);
  }
};

// A count="" as assimp reads it (pugixml's as_uint / as_int: blanks, a sign, decimal or 0x hex);
// the largest value for one too long to hold or a negative one (refused as too large: no array
// has a negative length, and assimp turns one into a size_t).
std::uint64_t count_value(const char* s) {
  while (std::isspace(static_cast<unsigned char>(*s))) ++s;
  bool negative = false;
  if (*s == '-' || *s == '+') negative = *s++ == '-';
  unsigned base = 10;
  if (s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    s += 2;
  }
  constexpr std::uint64_t kHuge = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t n = 0;
  for (;; ++s) {
    const auto c = static_cast<unsigned char>(*s);
    unsigned digit = 0;
    if (std::isdigit(c))
      digit = static_cast<unsigned>(c - '0');
    else if (base == 16 && std::isxdigit(c))
      digit = static_cast<unsigned>(std::tolower(c) - 'a' + 10);
    else
      break;
    n = n > (kHuge - digit) / base ? kHuge : n * base + digit;
  }
  return negative && n > 0 ? kHuge : n;
}

void XMLCALL on_start(void* user, const XML_Char* name, const XML_Char** attributes) {
  Scan& s = *static_cast<Scan*>(user);
  if (!s.error.empty()) return;
  if (static_cast<int>(s.elements.size()) >= kMaxColladaElementDepth)
    return s.fail("XML elements nested more than " + std::to_string(kMaxColladaElementDepth) +
                  " deep (docs/outputs.md, Limits)");
  const std::string tag = name;
  const char *id = nullptr, *node_name = nullptr, *url = nullptr;
  for (const XML_Char** a = attributes; a[0]; a += 2) {
    const std::string key = a[0];
    if (key == "id")
      id = a[1];
    else if (key == "name")
      node_name = a[1];
    else if (key == "url")
      url = a[1];
    else if ((key == "count" || key == "stride") && count_value(a[1]) > s.text_bytes)
      return s.fail("<" + tag + " " + key + "=\"" + a[1] + "\"> counts more items than the file's " +
                    std::to_string(s.text_bytes) + " bytes could hold");
  }
  // An array without its count: assimp 5.2 reads through a null pointer (found by the mesh fuzz
  // target). Every COLLADA array element (<float_array>, <int_array>, <Name_array>, ...) has one.
  // A count that is not the number of items the text holds (one that does not read as a whole
  // number is 0 to assimp) took it through a null pointer too: the items are counted below.
  Open kind = Open::kOther;
  if (tag.size() > 6 && tag.compare(tag.size() - 6, 6, "_array") == 0) {
    const char* count = nullptr;
    for (const XML_Char** a = attributes; a[0]; a += 2)
      if (std::string(a[0]) == "count") count = a[1];
    if (!count) return s.fail("<" + tag + "> without its count=\"\" (COLLADA arrays say how many items they hold)");
    kind = Open::kArray;
    s.array_tag = tag;
    s.array_count = count_value(count);
    s.array_items = 0;
    s.in_item = false;
  }
  // A primitive's index lists, whose text assimp reads as whole numbers.
  if (tag == "p" || tag == "vcount" || tag == "v" || tag == "h") kind = Open::kIndexList;
  if (kind == Open::kArray && !s.elements.empty() && s.elements.back() == Open::kArray)
    return s.fail("<" + tag + "> inside another array");
  if (tag == "node" || tag == "visual_scene") {
    kind = tag == "node" ? Open::kNode : Open::kScene;
    if (kind == Open::kNode && ++s.node_depth > kMaxColladaNodeDepth)
      return s.fail("<node>s nested more than " + std::to_string(kMaxColladaNodeDepth) +
                    " deep (docs/outputs.md, Limits)");
    const std::size_t index = s.nodes.size();
    SceneNode n;
    n.line = s.line();
    n.label = tag + " '" + (id && *id ? id : node_name ? node_name : "") + "'";
    s.nodes.push_back(std::move(n));
    if (id && (kind == Open::kScene || s.scopes.empty())) s.library_ids[id].insert(index);
    if (id) s.names_and_ids[id].insert(index);
    // assimp names a scene without a name "Scene".
    if (node_name || kind == Open::kScene) s.names_and_ids[node_name ? node_name : "Scene"].insert(index);
    if (!s.scopes.empty()) s.nodes[s.scopes.back()].children.push_back(index);
    s.scopes.push_back(index);
  } else if (tag == "instance_node" && url && url[0] == '#' && !s.scopes.empty()) {
    // assimp skips (and logs) a reference that is not "#X".
    s.nodes[s.scopes.back()].instances.emplace_back(url + 1, s.line());
  }
  s.elements.push_back(kind);
}

void XMLCALL on_end(void* user, const XML_Char*) {
  Scan& s = *static_cast<Scan*>(user);
  if (!s.error.empty() || s.elements.empty()) return;
  const Open kind = s.elements.back();
  s.elements.pop_back();
  if (kind == Open::kScene || kind == Open::kNode) s.scopes.pop_back();
  if (kind == Open::kArray && s.array_items != s.array_count)
    s.fail("<" + s.array_tag + " count=\"" + std::to_string(s.array_count) + "\"> holds " +
           std::to_string(s.array_items) + " items (COLLADA arrays hold as many as they say)");
  if (kind == Open::kNode) --s.node_depth;
}

// An index list (<p>, <vcount>, <v>, <h>) holds whole numbers and blanks only: assimp 5.2 reads
// "0VERTEX 1" as indices it then allocates gigabytes for (found by the mesh fuzz target).
void XMLCALL on_text(void* user, const XML_Char* text, int length) {
  Scan& s = *static_cast<Scan*>(user);
  if (!s.error.empty() || s.elements.empty()) return;
  if (s.elements.back() == Open::kArray) {
    for (int i = 0; i < length; ++i) {
      const bool blank = text[i] == ' ' || text[i] == '\t' || text[i] == '\n' || text[i] == '\r';
      if (!blank && !s.in_item) ++s.array_items;
      s.in_item = !blank;
    }
    return;
  }
  if (s.elements.back() != Open::kIndexList) return;
  for (int i = 0; i < length; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (!std::isdigit(c) && c != ' ' && c != '\t' && c != '\n' && c != '\r') {
      char shown[8];
      std::snprintf(shown, sizeof shown, std::isprint(c) ? "'%c'" : "byte %u", static_cast<unsigned>(c));
      return s.fail(std::string("an index list holds ") + shown +
                    ": a COLLADA primitive's <p>, <vcount>, <v> and <h> hold whole numbers only");
    }
  }
}

void XMLCALL on_doctype(void* user, const XML_Char*, const XML_Char*, const XML_Char*, int) {
  static_cast<Scan*>(user)->fail("a DOCTYPE (COLLADA files have none, and trackbench reads no XML entities)");
}

// The tree assimp would build, without building it: the nodes below every node with each
// <instance_node> expanded, how many and how deep, and no node inside itself.
void check_expanded(const Scan& s) {
  struct Edge {
    std::size_t to;
    const std::pair<std::string, long>* instance;  // null for a <node> written inside
  };
  const std::size_t n = s.nodes.size();
  std::vector<std::vector<Edge>> edges(n);
  for (std::size_t v = 0; v < n; ++v) {
    for (const std::size_t c : s.nodes[v].children) edges[v].push_back({c, nullptr});
    // assimp takes the one node of the library with that id, else the first node of the scene of
    // that name or id: here every node that may be it.
    for (const auto& instance : s.nodes[v].instances) {
      const auto in = [&instance](const std::map<std::string, std::set<std::size_t>>& index) {
        const auto it = index.find(instance.first);
        return it == index.end() ? nullptr : &it->second;
      };
      const std::set<std::size_t>* targets = in(s.library_ids);
      if (!targets) targets = in(s.names_and_ids);
      if (!targets) continue;  // assimp skips (and logs) a node it cannot find
      for (const std::size_t t : *targets) edges[v].push_back({t, &instance});
    }
  }
  enum class State : char { kNew, kOnPath, kDone };
  std::vector<State> state(n, State::kNew);
  std::vector<std::uint64_t> count(n, 0);  // the node and all below it, saturated past the limit
  std::vector<int> below(n, 0);            // levels below it
  // Depth first without recursion (the tree may be deep): the path of nodes, with the next edge
  // of each to follow.
  std::vector<std::pair<std::size_t, std::size_t>> path;
  for (std::size_t root = 0; root < n; ++root) {
    if (state[root] != State::kNew) continue;
    state[root] = State::kOnPath;
    path.push_back({root, 0});
    while (!path.empty()) {
      const std::size_t v = path.back().first;
      if (path.back().second < edges[v].size()) {
        const Edge e = edges[v][path.back().second++];
        if (state[e.to] == State::kOnPath) {
          const SceneNode& w = s.nodes[e.to];
          throw ConfigError(e.instance ? "line " + std::to_string(e.instance->second) + ": <instance_node url=\"#" +
                                             e.instance->first + "\"> puts " + w.label + " inside itself"
                                       : "line " + std::to_string(w.line) + ": " + w.label +
                                             " is inside itself through <instance_node>s");
        }
        if (state[e.to] == State::kNew) {
          state[e.to] = State::kOnPath;
          path.push_back({e.to, 0});
        }
        continue;
      }
      std::uint64_t c = 1;
      int d = 0;
      for (const Edge& e : edges[v]) {
        c = std::min(c + count[e.to], kMaxColladaNodes + 1);
        d = std::max(d, below[e.to] + 1);
      }
      count[v] = c;
      below[v] = d;
      state[v] = State::kDone;
      path.pop_back();
      const SceneNode& node = s.nodes[v];
      if (d > kMaxColladaNodeDepth)
        throw ConfigError("line " + std::to_string(node.line) + ": " + node.label + " has nodes more than " +
                          std::to_string(kMaxColladaNodeDepth) +
                          " levels below it once its <instance_node>s are expanded (docs/outputs.md, Limits)");
      if (c > kMaxColladaNodes)
        throw ConfigError("line " + std::to_string(node.line) + ": " + node.label + " stands for more than " +
                          std::to_string(kMaxColladaNodes) +
                          " nodes once its <instance_node>s are expanded (docs/outputs.md, Limits)");
    }
  }
}

}  // namespace

void check_collada_text(const std::string& text) {
  // The structure alone matters here (element and attribute names are ASCII, ids are compared
  // byte for byte), so the text is read as ISO-8859-1, in which every byte is a character: a
  // file whose declared encoding expat does not know, or that breaks its UTF-8, is still read.
  // A UTF-8 byte-order mark is skipped; UTF-16 (a BOM of its own) is left to expat to detect.
  std::size_t skip = 0;
  const char* encoding = "ISO-8859-1";
  if (text.rfind("\xEF\xBB\xBF", 0) == 0)
    skip = 3;
  else if (text.rfind("\xFE\xFF", 0) == 0 || text.rfind("\xFF\xFE", 0) == 0)
    encoding = nullptr;
  const std::unique_ptr<std::remove_pointer_t<XML_Parser>, void (*)(XML_Parser)> parser(XML_ParserCreate(encoding),
                                                                                        &XML_ParserFree);
  if (!parser) throw std::bad_alloc();
  Scan s;
  s.parser = parser.get();
  s.text_bytes = text.size();
  XML_SetUserData(s.parser, &s);
  XML_SetElementHandler(s.parser, &on_start, &on_end);
  XML_SetCharacterDataHandler(s.parser, &on_text);
  XML_SetStartDoctypeDeclHandler(s.parser, &on_doctype);
  const std::size_t length = text.size() - skip;
  if (length > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw ConfigError("larger than the COLLADA pre-scan reads");  // not reached: mesh files are bounded far below
  const XML_Status status = XML_Parse(s.parser, text.data() + skip, static_cast<int>(length), XML_TRUE);
  if (!s.error.empty()) throw ConfigError(s.error);
  if (status != XML_STATUS_OK)
    throw ConfigError("line " + std::to_string(XML_GetCurrentLineNumber(s.parser)) + ": not well-formed XML (" +
                      XML_ErrorString(XML_GetErrorCode(s.parser)) + ")");
  check_expanded(s);
}

}  // namespace trackbench
