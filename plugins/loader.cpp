#include "plugins/loader.h"

#include <dlfcn.h>
#include <elf.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <stdexcept>
#include <vector>

#include "plugins/guard.h"
#include "plugins/plugin.h"

namespace trackbench {

namespace {

struct LoaderState {
  std::recursive_mutex mutex;  // a Python plugin may load a scenario that lists plugins
  std::set<std::string> loaded;
  PythonPluginLoader python;
};
LoaderState& state() {
  static LoaderState s;
  return s;
}

// Adds the plugin's entries with the plugin file as their origin.
class Registrar final : public PluginRegistrar {
 public:
  explicit Registrar(std::string origin) : origin_(std::move(origin)) {}
  // The controller runs on a worker thread of its own, with its failures caught (plugins/guard.h).
  void add_controller(ControllerEntry entry) override {
    entry.origin = origin_;
    const std::string label = "controller '" + entry.name + "' (plugin " + origin_ + ")";
    trackbench::add_controller(guard_controller_entry(std::move(entry), GuardSettings{label, true, {}, {}}));
  }
  void add_wheel_loop(WheelLoopEntry entry) override {
    entry.origin = origin_;
    trackbench::add_wheel_loop(std::move(entry));
  }

 private:
  std::string origin_;
};

// The machine a plugin is built for, as its ELF header's e_machine names it.
std::string machine_name(unsigned machine) {
  switch (machine) {
    case EM_386: return "x86 (32-bit)";
    case EM_X86_64: return "x86-64";
    case EM_AARCH64: return "AArch64";
    case EM_ARM: return "ARM (32-bit)";
    case EM_RISCV: return "RISC-V";
    case EM_PPC: return "PowerPC";
    case EM_PPC64: return "PowerPC64";
    case EM_S390: return "s390x";
    case EM_MIPS: return "MIPS";
    case EM_SPARCV9: return "SPARC V9";
#ifdef EM_LOONGARCH
    case EM_LOONGARCH: return "LoongArch";
#endif
    default: return "e_machine " + std::to_string(machine);
  }
}

#if defined(__x86_64__)
constexpr unsigned kThisMachine = EM_X86_64;
#elif defined(__aarch64__)
constexpr unsigned kThisMachine = EM_AARCH64;
#elif defined(__i386__)
constexpr unsigned kThisMachine = EM_386;
#elif defined(__arm__)
constexpr unsigned kThisMachine = EM_ARM;
#elif defined(__riscv)
constexpr unsigned kThisMachine = EM_RISCV;
#elif defined(__powerpc64__)
constexpr unsigned kThisMachine = EM_PPC64;
#elif defined(__s390x__)
constexpr unsigned kThisMachine = EM_S390;
#else
#error "the plugin loader does not know this machine's ELF e_machine: add it"
#endif

// Checks what dlopen would trust: an ELF shared object of this machine's class, byte order and
// architecture, whose segments lie within the file. dlopen maps the segments: one past the end
// of a truncated file is a SIGBUS at load, and a foreign library's error is "No such file or
// directory" (glibc reports the last path it tried). Throws std::runtime_error with one line.
void check_elf_file(const std::string& path) {
#if UINTPTR_MAX > 0xffffffffu
  using Ehdr = Elf64_Ehdr;
  using Phdr = Elf64_Phdr;
#else
  using Ehdr = Elf32_Ehdr;
  using Phdr = Elf32_Phdr;
#endif
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the plugin: " + std::string(std::strerror(errno)));
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  unsigned char ident[EI_NIDENT] = {};
  in.read(reinterpret_cast<char*>(ident), EI_NIDENT);
  if (!in || std::memcmp(ident, ELFMAG, SELFMAG) != 0)
    throw std::runtime_error("not a shared library (no ELF header): a C++ plugin is a .so built against trackbench");
  const unsigned char this_class = sizeof(void*) == 8 ? ELFCLASS64 : ELFCLASS32;
  const unsigned char this_data = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ ? ELFDATA2LSB : ELFDATA2MSB;
  if (ident[EI_CLASS] != this_class || ident[EI_DATA] != this_data) {
    const std::string theirs = std::string(ident[EI_CLASS] == ELFCLASS64 ? "64" : "32") + "-bit " +
                               (ident[EI_DATA] == ELFDATA2LSB ? "little" : "big") + "-endian";
    const std::string ours = std::string(this_class == ELFCLASS64 ? "64" : "32") + "-bit " +
                             (this_data == ELFDATA2LSB ? "little" : "big") + "-endian";
    throw std::runtime_error("built for another machine (" + theirs + "), this one is " + ours +
                             ": rebuild the plugin here");
  }
  Ehdr eh{};
  in.seekg(0);
  in.read(reinterpret_cast<char*>(&eh), sizeof eh);
  if (!in) throw std::runtime_error("truncated: " + std::to_string(size) + " bytes, shorter than its ELF header");
  if (eh.e_machine != kThisMachine)
    throw std::runtime_error("built for " + machine_name(eh.e_machine) + ", this machine is " +
                             machine_name(kThisMachine) + ": rebuild the plugin here");
  if (eh.e_type != ET_DYN) throw std::runtime_error("not a shared library (ELF type " + std::to_string(eh.e_type) + ")");
  if (eh.e_phentsize != sizeof(Phdr) || eh.e_phnum == 0)
    throw std::runtime_error("malformed ELF header (no program headers of this machine's size)");
  const std::uint64_t headers_end = static_cast<std::uint64_t>(eh.e_phoff) + std::uint64_t{eh.e_phnum} * sizeof(Phdr);
  if (eh.e_phoff > size || headers_end > size)
    throw std::runtime_error("truncated: its program headers end at byte " + std::to_string(headers_end) +
                             ", the file has " + std::to_string(size) + " (an incomplete copy?)");
  std::vector<Phdr> ph(eh.e_phnum);
  in.seekg(static_cast<std::streamoff>(eh.e_phoff));
  in.read(reinterpret_cast<char*>(ph.data()), static_cast<std::streamsize>(ph.size() * sizeof(Phdr)));
  if (!in) throw std::runtime_error("cannot read its program headers");
  for (std::size_t i = 0; i < ph.size(); ++i) {
    if (ph[i].p_type != PT_LOAD) continue;
    const std::uint64_t offset = ph[i].p_offset, filesz = ph[i].p_filesz;
    if (offset > size || filesz > size - offset)
      throw std::runtime_error("truncated: its segment " + std::to_string(i) + " ends at byte " +
                               std::to_string(offset + filesz) + ", the file has " + std::to_string(size) +
                               " (an incomplete copy?)");
  }
}

void load_shared_library(const std::string& path) {
  check_elf_file(path);
  // RTLD_LOCAL: a plugin's symbols (its own copy of trackbench's static code) stay its own.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    throw std::runtime_error("cannot load plugin: " + std::string(why ? why : "unknown reason"));
  }
  using AbiFn = const char* (*)();
  using RegisterFn = void (*)(PluginRegistrar&);
  auto abi = reinterpret_cast<AbiFn>(dlsym(handle, "trackbench_plugin_abi"));
  auto add = reinterpret_cast<RegisterFn>(dlsym(handle, "trackbench_plugin_register"));
  if (!abi || !add) {
    dlclose(handle);
    throw std::runtime_error(std::string("not a trackbench plugin: no ") +
                             (!abi ? "trackbench_plugin_abi" : "trackbench_plugin_register") +
                             " entry point (define one with TRACKBENCH_PLUGIN, plugins/plugin.h)");
  }
  const std::string theirs = abi();
  if (theirs != TRACKBENCH_PLUGIN_ABI) {
    dlclose(handle);
    throw std::runtime_error("built against " + theirs + "; this is " + TRACKBENCH_PLUGIN_ABI + ": rebuild the plugin");
  }
  // Never closed: the entries' functions live in the library.
  Registrar registrar(path);
  try {
    add(registrar);
  } catch (const std::exception& e) {
    throw std::runtime_error(e.what());
  }
}

}  // namespace

void set_python_plugin_loader(PythonPluginLoader loader) {
  const std::lock_guard<std::recursive_mutex> lock(state().mutex);
  state().python = std::move(loader);
}

bool plugin_loaded(const std::string& path) {
  const std::lock_guard<std::recursive_mutex> lock(state().mutex);
  return state().loaded.count(path) != 0;
}

void load_plugin(const std::string& path) {
  const std::lock_guard<std::recursive_mutex> lock(state().mutex);
  if (state().loaded.count(path)) return;
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".py") {
    if (!state().python)
      throw std::runtime_error("a Python plugin needs trackbench built with Python support (pybind11-dev, "
                               "python3-dev: scripts/setup installs them)");
    state().python(path);
  } else {
    load_shared_library(path);
  }
  state().loaded.insert(path);
}

}  // namespace trackbench
