#include "sensors/camera/image_effects.h"

#include <algorithm>
#include <cmath>
#include <future>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace gvo::camera {

void ImageEffectsOptions::Check(Checker c) const {
  c.Range("full_well_e", full_well_e, "[10, 1e7]");
  c.Range("read_noise_e", read_noise_e, "[0, 1000]");
  c.Range("exposure_sigma_log2", exposure_sigma_log2, "[0, 3]");
  c.Range("exposure_tau_s", exposure_tau_s, "[0.05, 1000]");
  c.Range("vignetting_strength", vignetting_strength, "[0, 1]");
  c.Range("exposure_time_s", exposure_time_s, "(0, 0.1]");
  c.Range("optics_blur_px", optics_blur_px, "[0, 5]");
  c.Range("rectification_dy_px", rectification_dy_px, "[-5, 5]");
  c.Range("rectification_roll_deg", rectification_roll_deg, "[-2, 2]");
  c.Range("distortion_k1", distortion_k1, "[-0.2, 0.2]");
}

bool ImageEffectsOptions::IsValid(std::string* why) const { return IsValidBy(*this, "camera.effects", why); }

ImageEffects::ImageEffects(const ImageEffectsOptions& o, uint64_t base_seed, int camera)
    : o_(o),
      camera_(camera),
      exposure_(DeriveSeed(DeriveSeed(base_seed, "camera_exposure"), static_cast<uint64_t>(camera))),
      shot_(DeriveSeed(DeriveSeed(base_seed, "camera_shot_noise"), static_cast<uint64_t>(camera))),
      read_(DeriveSeed(DeriveSeed(base_seed, "camera_read_noise"), static_cast<uint64_t>(camera))) {
  std::string why;
  if (!o_.IsValid(&why)) throw std::invalid_argument(why);
}

void DistortionMaps(const Eigen::Matrix3d& K, cv::Size size, double k1, cv::Mat* map_x, cv::Mat* map_y) {
  map_x->create(size, CV_32F);
  map_y->create(size, CV_32F);
  for (int v = 0; v < size.height; ++v)
    for (int u = 0; u < size.width; ++u) {
      const double xd = (u - K(0, 2)) / K(0, 0), yd = (v - K(1, 2)) / K(1, 1);
      double x = xd, y = yd;
      for (int it = 0; it < 8; ++it) {  // x (1 + k1 |x|^2) = x_d
        const double f = 1.0 + k1 * (x * x + y * y);
        x = xd / f, y = yd / f;
      }
      map_x->at<float>(v, u) = static_cast<float>(K(0, 0) * x + K(0, 2));
      map_y->at<float>(v, u) = static_cast<float>(K(1, 1) * y + K(1, 2));
    }
}

cv::Mat RectificationResidual(const cv::Mat& img, double dy_px, double roll_deg) {
  const cv::Point2f centre(0.5f * (img.cols - 1), 0.5f * (img.rows - 1));
  cv::Mat A = cv::getRotationMatrix2D(centre, roll_deg, 1.0);
  A.at<double>(1, 2) += dy_px;
  cv::Mat out;
  cv::warpAffine(img, out, A, img.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

cv::Mat MotionBlur(const cv::Mat& img, const Eigen::Matrix3d& K, const cv::Mat& depth, const Eigen::Isometry3d& T) {
  constexpr int kMaxSamples = 24;
  const Eigen::Matrix3d Kinv = K.inverse();
  cv::Mat out(img.size(), CV_32F);
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u) {
      const float z = depth.at<float>(v, u);
      // far (sky): only the rotation moves it
      const Eigen::Vector3d ray = Kinv * Eigen::Vector3d(u, v, 1.0);
      const Eigen::Vector3d p1 = z > 0.0f ? Eigen::Vector3d(T * (ray * z)) : Eigen::Vector3d(T.linear() * ray);
      if (!(p1.z() > 1e-6)) {
        out.at<float>(v, u) = img.at<float>(v, u);
        continue;
      }
      const Eigen::Vector3d h = K * p1;
      const double du = h.x() / h.z() - u, dv = h.y() / h.z() - v;
      const int n = std::min(kMaxSamples, 1 + static_cast<int>(std::ceil(std::hypot(du, dv))));
      if (n <= 1) {
        out.at<float>(v, u) = img.at<float>(v, u);
        continue;
      }
      // the pixel integrates the scene point's track from the start to the end
      double sum = 0.0;
      for (int k = 0; k < n; ++k) {
        const double s = static_cast<double>(k) / (n - 1);
        const float x = static_cast<float>(std::clamp(u - s * du, 0.0, img.cols - 1.0));
        const float y = static_cast<float>(std::clamp(v - s * dv, 0.0, img.rows - 1.0));
        const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
        const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
        const float fx = x - x0, fy = y - y0;
        sum += (1 - fx) * (1 - fy) * img.at<float>(y0, x0) + fx * (1 - fy) * img.at<float>(y0, x1) +
               (1 - fx) * fy * img.at<float>(y1, x0) + fx * fy * img.at<float>(y1, x1);
      }
      out.at<float>(v, u) = static_cast<float>(sum / n);
    }
  return out;
}

void ImageEffects::Apply(cv::Mat* image, double dt_s, const Eigen::Matrix3d& K, const cv::Mat& depth,
                         const Eigen::Isometry3d& T_c1_c0) {
  if (!o_.Any()) return;
  cv::Mat f;
  image->convertTo(f, CV_32F);
  if (o_.motion_blur) {
    if (depth.size() != image->size() || depth.type() != CV_32FC1)
      throw std::invalid_argument("motion blur needs the image's depth map");
    f = MotionBlur(f, K, depth, T_c1_c0);
  }
  if (o_.optics_blur_px > 0.0) cv::GaussianBlur(f, f, cv::Size(0, 0), o_.optics_blur_px, o_.optics_blur_px, cv::BORDER_REPLICATE);
  if (tables_K_ != K) {  // the tables below belong to one intrinsic matrix
    distortion_map_x_.release();
    distortion_map_y_.release();
    vignetting_gain_.release();
    tables_K_ = K;
  }
  if (o_.distortion_k1 != 0.0) {
    if (distortion_map_x_.size() != f.size()) DistortionMaps(K, f.size(), o_.distortion_k1, &distortion_map_x_, &distortion_map_y_);
    cv::Mat d;
    cv::remap(f, d, distortion_map_x_, distortion_map_y_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    f = d;
  }
  if (camera_ == 1 && o_.Rectification()) f = RectificationResidual(f, o_.rectification_dy_px, o_.rectification_roll_deg);
  if (o_.vignetting) {
    // cos^4 of the ray's angle: (1 + (x^2 + y^2))^-2 on the normalised image plane
    if (vignetting_gain_.size() != f.size()) {
      vignetting_gain_.create(f.size(), CV_32F);
      for (int v = 0; v < f.rows; ++v)
        for (int u = 0; u < f.cols; ++u) {
          const double x = (u - K(0, 2)) / K(0, 0), y = (v - K(1, 2)) / K(1, 1);
          const double c4 = 1.0 / ((1.0 + x * x + y * y) * (1.0 + x * x + y * y));
          vignetting_gain_.at<float>(v, u) = static_cast<float>(1.0 - o_.vignetting_strength * (1.0 - c4));
        }
    }
    f = f.mul(vignetting_gain_);
  }
  if (o_.exposure) {
    // Ornstein-Uhlenbeck in log2 gain, exact discretisation
    if (!started_) {
      log2_gain_ = o_.exposure_sigma_log2 * exposure_.Normal();
    } else {
      const double a = std::exp(-std::max(dt_s, 0.0) / o_.exposure_tau_s);
      log2_gain_ = a * log2_gain_ + o_.exposure_sigma_log2 * std::sqrt(1.0 - a * a) * exposure_.Normal();
    }
    f *= std::exp2(log2_gain_);
  }
  started_ = true;
  if (o_.noise) {
    const double e_per_dn = o_.full_well_e / 255.0;
    for (int v = 0; v < f.rows; ++v)
      for (int u = 0; u < f.cols; ++u) {
        const double e = std::max(0.0, static_cast<double>(f.at<float>(v, u))) * e_per_dn;
        const double shot = std::sqrt(e) * shot_.ZigguratNormal();
        const double read = o_.read_noise_e * read_.ZigguratNormal();
        f.at<float>(v, u) = static_cast<float>((e + shot + read) / e_per_dn);
      }
  }
  f.convertTo(*image, CV_8U);  // rounds and saturates to [0, 255]
}

void ApplyPairEffects(ImageEffects* left, ImageEffects* right, cv::Mat* image_left, cv::Mat* image_right, double dt_s,
                      const PairInputs& in) {
  std::future<void> r = std::async(std::launch::async, [&] {
    right->Apply(image_right, dt_s, in.K_right, in.depth_right_m, in.T_c1_c0_right);
  });
  try {
    left->Apply(image_left, dt_s, in.K_left, in.depth_left_m, in.T_c1_c0_left);
  } catch (...) {
    r.wait();  // the right camera's thread still uses its arguments
    throw;
  }
  r.get();
}

}  // namespace gvo::camera
