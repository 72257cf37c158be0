// Small PNG line and scatter plots for evaluation reports, drawn with OpenCV.
//
// A plot is one axes box on a white canvas: a title above it, tick labels and
// grid lines at "nice" steps (1, 2 or 5 times a power of ten), the x label
// below and the y label (rotated) to the left, and a legend in the top-right
// corner inside the box. Each Series is drawn as a polyline, as markers, or
// both. A NaN in xs or ys breaks the polyline there (use it for data gaps).
//
// The output bytes depend only on the arguments: the same plot renders to the
// same PNG file on every run (no time stamps, no text metadata).
//
// Pitfalls:
// - xs and ys of a series must have the same length (std::invalid_argument).
// - With equal_aspect the axes keep one metre per pixel in x and y, so a long
//   thin path leaves empty space on the short axis; that is intended.
// - Text uses cv::FONT_HERSHEY_SIMPLEX, which has ASCII glyphs only; other
//   bytes are replaced by '?'.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gvo::tools::plot {

struct Color {
  uint8_t r = 0, g = 0, b = 0;
};

// A colour-blind-safe palette (Okabe-Ito, then gray); i wraps around.
Color PaletteColor(int i);

enum class Marker { kNone, kCircle, kSquare, kTriangle, kCross };

struct Series {
  std::string name;        // legend entry; an empty name is left out of the legend
  std::vector<double> xs;  // data coordinates; NaN breaks the line
  std::vector<double> ys;
  Color color;
  bool line = true;               // join consecutive finite points
  Marker marker = Marker::kNone;  // drawn at every finite point
  int line_width = 2;             // pixels
};

struct PlotOptions {
  int width = 1000;           // canvas size in pixels (>= 300 x 200)
  int height = 700;
  bool equal_aspect = false;  // same data units per pixel in x and y
  bool y_from_zero = false;   // include y = 0 in the y range
  bool x_from_zero = false;   // include x = 0 in the x range
  // True if the options can render; otherwise says why.
  bool IsValid(std::string* why) const;
};

// Renders the plot and returns the PNG file's bytes.
// Throws std::invalid_argument on invalid options or mismatched series.
std::string RenderLinePlotPng(const std::string& title, const std::string& xlabel, const std::string& ylabel,
                              const std::vector<Series>& series, const PlotOptions& options);

// A histogram of the finite values in bins of `width` over [lo, hi), as a PNG; the title
// gives the count and how many fell outside the axis.
std::string RenderHistogramPng(const std::string& title, const std::string& xlabel, const std::vector<double>& values,
                               double lo, double hi, double width);

// Renders and writes the PNG atomically (gvo::WriteFileAtomically).
void LinePlot(const std::string& path, const std::string& title, const std::string& xlabel,
              const std::string& ylabel, const std::vector<Series>& series, bool equal_aspect);
void LinePlot(const std::string& path, const std::string& title, const std::string& xlabel,
              const std::string& ylabel, const std::vector<Series>& series, const PlotOptions& options);

// The tick positions used for an axis spanning [lo, hi]: multiples of a step
// of 1, 2 or 5 times a power of ten, about `target` of them, inside [lo, hi].
std::vector<double> NiceTicks(double lo, double hi, int target, double* step);
// A tick label with as many decimals as the step needs ("-0" prints as "0").
std::string FormatTick(double v, double step);

}  // namespace gvo::tools::plot
