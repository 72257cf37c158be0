// gvo_image_dither: a KITTI folder with another draw of pixel noise (tools/dataset/image_dither.h),
// for the VO variant study's test-retest reliability of the real clip.
//   gvo_image_dither KITTI_FOLDER --sigma GREY --seed N --out DIR
// Exit 0 on success, 2 on bad input (the message names the file, frame or option; nothing
// is written).
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "sensors/common/error.h"
#include "tools/dataset/image_dither.h"

namespace {

constexpr const char* kUsage = "usage: gvo_image_dither KITTI_FOLDER --sigma GREY --seed N --out DIR\n";

int Fail(const std::string& why) {
  std::fprintf(stderr, "gvo_image_dither: %s\n", why.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (argc != 8) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  gvo::tools::DitherOptions o;
  std::string out;
  bool sigma = false, seed = false;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i], value = argv[i + 1];
    char* end = nullptr;
    errno = 0;
    if (key == "--sigma") {
      o.sigma_grey = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || errno != 0) return Fail("--sigma: expected a number, got '" + value + "'");
      sigma = true;
    } else if (key == "--seed") {
      const unsigned long long v = std::strtoull(value.c_str(), &end, 10);
      if (value.empty() || value[0] == '-' || *end != '\0' || errno != 0)
        return Fail("--seed: expected a whole number, got '" + value + "'");
      o.seed = v;
      seed = true;
    } else if (key == "--out") {
      out = value;
    } else {
      return Fail("unknown option '" + key + "'; " + kUsage);
    }
  }
  if (!sigma || !seed || out.empty()) return Fail(std::string("--sigma, --seed and --out are required; ") + kUsage);
  try {
    const size_t n = gvo::tools::DitherKittiFolder(argv[1], o, out);
    std::printf("%zu pairs written to %s\n", n, out.c_str());
  } catch (const gvo::InputError& e) {
    return Fail(e.what());
  } catch (const std::exception& e) {  // a disk that fills, a folder that cannot be renamed
    std::fprintf(stderr, "gvo_image_dither: %s\n", e.what());
    return 1;
  }
  return 0;
}
