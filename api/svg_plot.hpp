// Hand-written SVG figures (no plotting library in the stack): line plots in stacked panels with
// axes, "nice" ticks, units and legends, and a free drawing canvas for stick figures.
#pragma once

#include <string>
#include <vector>

namespace gaitopt::api {

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::string color = "#000000";
  bool dashed = false;
};

// One panel: curves against a shared x axis.
struct Panel {
  std::string title;    // above the panel, e.g. "hip"
  std::string y_label;  // with units, e.g. "angle [rad]"
  std::vector<Series> series;
  std::vector<double> vertical_lines;  // dotted markers (e.g. the take-off time)
  // Shaded x intervals (e.g. the flight phase), with one legend label for all of them.
  std::vector<std::pair<double, double>> bands;
  std::string band_label;
};

// Panels stacked vertically, one x axis range for all.
struct Figure {
  std::string title;
  std::string x_label;  // with units, e.g. "t [s]"
  double x_min = 0.0, x_max = 1.0;
  std::vector<Panel> panels;
  int width = 760;         // [px]
  int panel_height = 230;  // [px]
};

std::string renderSvg(const Figure& figure);

// "Nice" tick positions (1, 2 or 5 times a power of ten) covering [lo, hi], about `target` of
// them; the axis range is [ticks.front(), ticks.back()].
std::vector<double> niceTicks(double lo, double hi, int target = 5);
// A tick label without trailing noise ("0.25", "-100", "1e-05").
std::string tickLabel(double value, double step);

// A canvas in world metres (x right, z up) for drawings such as stick figures.
class Canvas {
 public:
  // The world box [x0, x1] x [z0, z1] drawn at `scale` px per metre, with a margin [px].
  Canvas(double x0, double x1, double z0, double z1, double scale, int margin = 30);
  void line(double xa, double za, double xb, double zb, const std::string& color, double width,
            bool dashed = false, double opacity = 1.0);
  // One path through the points (x[i], z[i]), so that a dash pattern runs along all of it.
  void polyline(const std::vector<double>& x, const std::vector<double>& z,
                const std::string& color, double width, bool dashed = false, double opacity = 1.0);
  void circle(double x, double z, double radius_px, const std::string& fill, double opacity = 1.0);
  void text(double x, double z, const std::string& s, int size = 12,
            const std::string& anchor = "middle", double dz_px = 0.0);
  // Text at a pixel position of the whole picture (titles, legends).
  void textPx(double px, double py, const std::string& s, int size = 12,
              const std::string& anchor = "start", const std::string& weight = "normal");
  void linePx(double xa, double ya, double xb, double yb, const std::string& color, double width,
              bool dashed = false, double opacity = 1.0);
  std::string svg() const;

 private:
  double px(double x) const;
  double py(double z) const;
  double x0_, z1_, scale_;
  int margin_, width_, height_;
  std::string body_;
};

// Escapes &, <, > and quotes for SVG text.
std::string escapeXml(const std::string& s);

}  // namespace gaitopt::api
