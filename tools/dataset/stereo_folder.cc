#include "tools/dataset/stereo_folder.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>


#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/common/png_io.h"
#include "sensors/camera/stereo_calib.h"
#include "tools/io/csv.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

// A PNG file as a cv::Mat of 1 to 4 8-bit channels (B, G, R order), or empty with *why
cv::Mat ReadPngMat(const std::string& path, std::string* why) {
  PngImage png;
  if (!ReadPngFile(path, &png, why)) return cv::Mat();
  return cv::Mat(png.height, png.width, CV_8UC(png.channels), png.pixels.data()).clone();
}

// The PNG files of a folder, sorted; their names must be consecutive integers.
std::vector<std::string> ListFrames(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string n = e.path().filename().string();
    if (n.size() > 4 && n.substr(n.size() - 4) == ".png") names.push_back(n);
  }
  std::sort(names.begin(), names.end());
  if (names.empty()) throw InputError(dir + ": no PNG frames (expected NNNNNN.png)");
  long first = -1;
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string stem = names[i].substr(0, names[i].size() - 4);
    char* end = nullptr;
    const long k = std::strtol(stem.c_str(), &end, 10);
    if (stem.empty() || *end != '\0' || k < 0)
      throw InputError(dir + "/" + names[i] + ": expected a frame named by its index, NNNNNN.png");
    if (i == 0) first = k;
    if (k != first + static_cast<long>(i)) {
      char want[32];
      std::snprintf(want, sizeof(want), "%06ld.png", first + static_cast<long>(i));
      throw InputError(dir + "/" + want + ": frame " + std::to_string(first + static_cast<long>(i)) +
                       " is missing (the next file is " + names[i] + ")");
    }
  }
  std::vector<std::string> paths;
  for (const auto& n : names) paths.push_back(dir + "/" + n);
  return paths;
}

// Reads P0 and P1 of a KITTI calib.txt.
void ReadKittiCalib(const std::string& path, est::StereoRig* rig) {
  std::istringstream in(ReadFileOrThrow(path));
  std::string line;
  std::vector<std::vector<double>> unlabelled;
  std::vector<double> p0, p1;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    std::istringstream ls(line);
    std::string first;
    if (!(ls >> first)) continue;
    std::string label;
    std::vector<double> v;
    if (first.back() == ':') {
      label = first.substr(0, first.size() - 1);
    } else {
      ls.clear();
      ls.str(line);
    }
    std::string tok;
    while (ls >> tok) {
      char* end = nullptr;
      const double x = std::strtod(tok.c_str(), &end);
      if (*end != '\0' || !std::isfinite(x)) throw InputError(Where(path, n, "expected numbers, got '" + tok + "'"));
      v.push_back(x);
    }
    if (label.empty()) {
      if (v.size() != 12) throw InputError(Where(path, n, "expected a 3x4 projection matrix (12 numbers)"));
      unlabelled.push_back(v);
    } else if (label == "P0" || label == "P1") {
      if (v.size() != 12) throw InputError(Where(path, n, label + ": expected 12 numbers"));
      (label == "P0" ? p0 : p1) = v;
    }
  }
  if (p0.empty() && unlabelled.size() >= 1) p0 = unlabelled[0];
  if (p1.empty() && unlabelled.size() >= 2) p1 = unlabelled[1];
  if (p0.empty() || p1.empty()) throw InputError(path + ": expected the projection matrices P0 and P1");
  rig->fx = p0[0];
  rig->fy = p0[5];
  rig->cx = p0[2];
  rig->cy = p0[6];
  if (!(rig->fx > 0.0) || p1[0] != p0[0]) throw InputError(path + ": P0 and P1 must share a positive focal length");
  rig->baseline_m = -p1[3] / p1[0];
  if (!(rig->baseline_m > 0.0 && rig->baseline_m < 10.0))
    throw InputError(path + ": P1[0][3] = -fx * baseline must give a baseline in (0, 10) m");
}

// frames.csv of a DATASET: frame,gps_week,tow_s, one row per frame, in order.
std::vector<double> ReadFramesCsv(const std::string& path, size_t n_frames) {
  std::istringstream in(ReadFileOrThrow(path));
  std::string line;
  int n = 0;
  std::vector<double> t;
  bool header = false;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != "frame,gps_week,tow_s") throw InputError(Where(path, n, "expected the header frame,gps_week,tow_s"));
      header = true;
      continue;
    }
    const std::vector<std::string> f = SplitComma(line);
    char* e0 = nullptr;
    char* e1 = nullptr;
    char* e2 = nullptr;
    const long frame = f.size() == 3 ? std::strtol(f[0].c_str(), &e0, 10) : -1;
    const long week = f.size() == 3 ? std::strtol(f[1].c_str(), &e1, 10) : -1;
    const double tow = f.size() == 3 ? std::strtod(f[2].c_str(), &e2) : NAN;
    if (f.size() != 3 || *e0 || *e1 || *e2 || f[0].empty() || f[1].empty() || f[2].empty())
      throw InputError(Where(path, n, "expected frame,gps_week,tow_s"));
    if (frame != static_cast<long>(t.size()))
      throw InputError(Where(path, n, "expected frame " + std::to_string(t.size()) + ", got " + f[0]));
    if (week < 0 || week > 10000 || !(tow >= 0.0 && tow < 604800.0))
      throw InputError(Where(path, n, "gps_week must be in [0, 10000] and tow_s in [0, 604800)"));
    const double s = week * 604800.0 + tow;
    if (!t.empty() && !(s > t.back())) throw InputError(Where(path, n, "frame times must increase"));
    t.push_back(s);
  }
  if (!header) throw InputError(path + ": expected the header frame,gps_week,tow_s");
  if (t.size() != n_frames)
    throw InputError(path + ": " + std::to_string(t.size()) + " rows for " + std::to_string(n_frames) + " frames");
  return t;
}

void RigFromCalibration(const std::string& path, est::StereoRig* rig) {
  const camera::StereoCalibration c = camera::ReadStereoCalibration(path);
  if (c.dist_left.cwiseAbs().maxCoeff() > 0.0 || c.dist_right.cwiseAbs().maxCoeff() > 0.0)
    throw InputError(path + ": distortion_coefficients: expected rectified images (zero distortion)");
  if ((c.K_left - c.K_right).cwiseAbs().maxCoeff() > 1e-9)
    throw InputError(path + ": camera_matrix_right: expected rectified images (the same K as the left camera)");
  rig->fx = c.K_left(0, 0);
  rig->fy = c.K_left(1, 1);
  rig->cx = c.K_left(0, 2);
  rig->cy = c.K_left(1, 2);
  rig->baseline_m = c.baseline_m;
  rig->width_px = c.width_px;
  rig->height_px = c.height_px;
  rig->T_cv = c.T_cv.matrix();
}

}  // namespace

StereoFolder OpenStereoCalibration(const std::string& stereo_dir, size_t n_frames) {
  StereoFolder f;
  f.dir = stereo_dir;
  f.layout = "dataset";
  RigFromCalibration(stereo_dir + "/calib.yaml", &f.rig);
  std::string why;
  if (!f.rig.IsValid(&why)) throw InputError(stereo_dir + "/calib.yaml: " + why);
  f.t_s = ReadFramesCsv(stereo_dir + "/frames.csv", n_frames);
  return f;
}

StereoFolder OpenStereoFolder(const std::string& dir_in, double kitti_rate_hz) {
  std::string dir = dir_in;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a folder (expected a stereo image folder)");
  StereoFolder f;
  f.dir = dir;
  // a DATASET, or its stereo/ folder
  for (const std::string& d : {dir + "/stereo", dir}) {
    if (!fs::exists(d + "/calib.yaml") && !fs::exists(d + "/frames.csv")) continue;
    f.layout = "dataset";
    RigFromCalibration(d + "/calib.yaml", &f.rig);
    if (!fs::is_directory(d + "/left") || !fs::is_directory(d + "/right"))
      throw InputError(d + ": expected left/ and right/ image folders beside calib.yaml");
    f.left = ListFrames(d + "/left");
    f.right = ListFrames(d + "/right");
    if (f.left.size() != f.right.size())
      throw InputError(d + ": " + std::to_string(f.left.size()) + " left frames but " +
                       std::to_string(f.right.size()) + " right frames");
    f.t_s = ReadFramesCsv(d + "/frames.csv", f.left.size());
    std::string why;
    if (!f.rig.IsValid(&why)) throw InputError(d + "/calib.yaml: " + why);
    return f;
  }
  std::string l, r;
  for (const auto& [a, b] : {std::pair<const char*, const char*>{"image_0", "image_1"}, {"image_l", "image_r"}})
    if (fs::is_directory(dir + "/" + a) && fs::is_directory(dir + "/" + b)) {
      l = dir + "/" + a;
      r = dir + "/" + b;
      break;
    }
  if (l.empty()) {
    // a run's folder holds its DATASET in dataset/: name it
    const std::string hint = fs::is_directory(dir + "/dataset/stereo") ? " (a run's folder: its DATASET is " + dir + "/dataset)" : "";
    throw InputError(dir + ": expected a DATASET's stereo/ (calib.yaml, frames.csv, left/, right/) or image_0/ and "
                     "image_1/ (or image_l/ and image_r/) with calib.txt (KITTI layout)" + hint);
  }
  f.layout = "kitti";
  ReadKittiCalib(dir + "/calib.txt", &f.rig);
  f.left = ListFrames(l);
  f.right = ListFrames(r);
  if (f.left.size() != f.right.size())
    throw InputError(dir + ": " + std::to_string(f.left.size()) + " left frames but " +
                     std::to_string(f.right.size()) + " right frames");
  for (size_t i = 0; i < f.left.size(); ++i)
    if (fs::path(f.left[i]).filename() != fs::path(f.right[i]).filename())
      throw InputError(f.right[i] + ": frame " + std::to_string(i) + " has no left twin " +
                       fs::path(f.left[i]).filename().string());
  const std::string times = dir + "/times.txt";
  if (fs::exists(times)) {
    f.t_s = ReadKittiTimes(times);
    if (f.t_s.size() != f.left.size())
      throw InputError(times + ": " + std::to_string(f.t_s.size()) + " times for " + std::to_string(f.left.size()) +
                       " frames");
  } else {
    for (size_t i = 0; i < f.left.size(); ++i) f.t_s.push_back(static_cast<double>(i) / kitti_rate_hz);
  }
  // the image size, from frame 0
  std::string why;
  const cv::Mat first = ReadPngMat(f.left[0], &why);
  if (first.empty()) throw InputError(f.left[0] + ": frame 0: not a readable PNG (" + why + ")");
  f.rig.width_px = first.cols;
  f.rig.height_px = first.rows;
  Eigen::Matrix3d C_cv;
  C_cv << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  f.rig.T_cv.setIdentity();
  f.rig.T_cv.topLeftCorner<3, 3>() = C_cv;
  if (!f.rig.IsValid(&why)) throw InputError(dir + "/calib.txt: " + why);
  return f;
}

std::vector<double> ReadKittiTimes(const std::string& path) {
  std::istringstream in(ReadFileOrThrow(path));
  std::string line;
  std::vector<double> t_s;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    char* end = nullptr;
    const double t = std::strtod(line.c_str(), &end);
    const bool rest_blank = end != nullptr && std::string(end).find_first_not_of(" \t\r") == std::string::npos;
    if (end == line.c_str() || !rest_blank || !std::isfinite(t) || (!t_s.empty() && !(t > t_s.back())))
      throw InputError(Where(path, n, "expected a time in seconds, increasing"));
    t_s.push_back(t);
  }
  return t_s;
}

cv::Mat LoadStereoImage(const StereoFolder& f, size_t i, bool right) {
  const std::string& path = right ? f.right.at(i) : f.left.at(i);
  const std::string where = path + ": frame " + std::to_string(i) + ": ";
  if (!fs::exists(path)) throw InputError(where + "missing");
  std::string why;
  const cv::Mat img = ReadPngMat(path, &why);
  if (img.empty()) throw InputError(where + "not a readable PNG (" + why + ")");
  if (img.type() != CV_8UC1) throw InputError(where + "expected 8-bit grayscale, got " + std::to_string(img.channels()) +
                                              " channel(s) of depth code " + std::to_string(img.depth()));
  if (img.cols != f.rig.width_px || img.rows != f.rig.height_px)
    throw InputError(where + "size " + std::to_string(img.cols) + "x" + std::to_string(img.rows) + ", expected " +
                     std::to_string(f.rig.width_px) + "x" + std::to_string(f.rig.height_px));
  return img;
}

std::vector<Eigen::Matrix4d> ReadKittiPoses(const std::string& path) {
  std::istringstream in(ReadFileOrThrow(path));
  std::string line;
  std::vector<Eigen::Matrix4d> poses;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream ls(line);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    int k = 0;
    std::string tok;
    while (ls >> tok) {
      char* end = nullptr;
      const double x = std::strtod(tok.c_str(), &end);
      if (*end != '\0' || !std::isfinite(x) || k >= 12)
        throw InputError(Where(path, n, "expected 12 numbers (a row-major 3x4 pose)"));
      T(k / 4, k % 4) = x;
      ++k;
    }
    if (k != 12) throw InputError(Where(path, n, "expected 12 numbers (a row-major 3x4 pose), got " + std::to_string(k)));
    if ((T.topLeftCorner<3, 3>() * T.topLeftCorner<3, 3>().transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3)
      throw InputError(Where(path, n, "the 3x3 block is not a rotation"));
    poses.push_back(T);
  }
  if (poses.empty()) throw InputError(path + ": no poses");
  return poses;
}

}  // namespace gvo::tools
