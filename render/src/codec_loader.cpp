#include <dlfcn.h>

#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <system_error>

#include "codec.hpp"

namespace myxo::render::codec {

namespace {
constexpr const char* kName = "libmyxo_codec.so";

// Where to look: beside the running executable (a copied or installed myxo with its module),
// then the module this build made (MYXO_CODEC_MODULE, its absolute path).
std::vector<std::string> candidates() {
  std::vector<std::string> paths;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) paths.push_back((exe.parent_path() / kName).string());
  paths.emplace_back(MYXO_CODEC_MODULE);
  return paths;
}

const Api* load(std::string& why) {
  for (const std::string& path : candidates()) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      why += (why.empty() ? "" : ", ") + path + " (missing)";
      continue;
    }
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);  // never closed: movies may still be open
    if (!handle) {
      const char* e = ::dlerror();
      why += (why.empty() ? "" : ", ") + path + " (" + (e ? e : "dlopen failed") + ")";
      continue;
    }
    using Entry = const Api* (*)();
    const auto entry = reinterpret_cast<Entry>(::dlsym(handle, "myxo_codec_api"));
    const Api* api = entry ? entry() : nullptr;
    if (api && api->abi == kAbi) return api;
    why += (why.empty() ? "" : ", ") + path + " (from another myxo build)";
  }
  return nullptr;
}
}  // namespace

const Api& api() {
  static std::once_flag once;
  static const Api* loaded = nullptr;
  static std::string why;
  std::call_once(once, [] { loaded = load(why); });
  if (!loaded) throw std::runtime_error(std::string("cannot load the image and movie encoders ") + kName + ": " + why);
  return *loaded;
}

}  // namespace myxo::render::codec
