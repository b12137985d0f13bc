#include "api/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace gaitopt::api {
namespace {

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f", v);
  return buffer;
}

constexpr int kLeftMargin = 78;    // y tick labels and the y label
constexpr int kRightMargin = 150;  // legend
constexpr int kTopMargin = 44;     // figure title
constexpr int kPanelGap = 52;      // panel title and x tick labels
constexpr int kBottomMargin = 44;  // x label
const char* kFont = "font-family=\"DejaVu Sans, Arial, sans-serif\"";

}  // namespace

std::string escapeXml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::vector<double> niceTicks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0.0, hi = 1.0;
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    const double pad = std::abs(hi) > 1e-12 ? 0.1 * std::abs(hi) : 1.0;
    lo -= pad, hi += pad;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / magnitude;
  const double step = (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * magnitude;
  const long first = static_cast<long>(std::floor(lo / step + 1e-9));
  const long last = static_cast<long>(std::ceil(hi / step - 1e-9));
  std::vector<double> ticks;
  for (long i = first; i <= last; ++i) ticks.push_back(static_cast<double>(i) * step);
  return ticks;
}

std::string tickLabel(double value, double step) {
  char buffer[32];
  if (std::abs(value) < 0.5 * step) value = 0.0;
  if (step >= 1e-3 && step < 1e5) {
    const int digits = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
    std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%.0e", value);
  }
  return buffer;
}

std::string renderSvg(const Figure& fig) {
  const int n = static_cast<int>(fig.panels.size());
  const int plot_w = fig.width - kLeftMargin - kRightMargin;
  const int height =
      kTopMargin + n * (fig.panel_height + kPanelGap) + kBottomMargin - kPanelGap + 28;
  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << fig.width << "\" height=\""
      << height << "\" viewBox=\"0 0 " << fig.width << " " << height << "\" " << kFont << ">\n";
  out << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  out << "<text x=\"" << fig.width / 2 << "\" y=\"24\" text-anchor=\"middle\" font-size=\"16\" "
      << "font-weight=\"bold\">" << escapeXml(fig.title) << "</text>\n";

  const std::vector<double> xt = niceTicks(fig.x_min, fig.x_max, 10);
  // The x range is the figure's own (time runs exactly over [0, T]); ticks inside it.
  const double x0 = fig.x_min, x1 = fig.x_max > fig.x_min ? fig.x_max : fig.x_min + 1.0;
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;

  for (int k = 0; k < n; ++k) {
    const Panel& p = fig.panels[k];
    const double top = kTopMargin + k * (fig.panel_height + kPanelGap) + 16;
    const double h = fig.panel_height;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Series& s : p.series)
      for (double v : s.y)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
    const std::vector<double> yt = niceTicks(lo, hi, 5);
    const double y0 = yt.front(), y1 = yt.back();
    const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
    auto X = [&](double x) { return kLeftMargin + (x - x0) / (x1 - x0) * plot_w; };
    auto Y = [&](double y) { return top + h - (y - y0) / (y1 - y0) * h; };

    out << "<g>\n<text x=\"" << kLeftMargin << "\" y=\"" << num(top - 8)
        << "\" font-size=\"13\" font-weight=\"bold\">" << escapeXml(p.title) << "</text>\n";
    for (const auto& [a, b] : p.bands) {
      out << "<rect x=\"" << num(X(std::max(a, x0))) << "\" y=\"" << num(top) << "\" width=\""
          << num(X(std::min(b, x1)) - X(std::max(a, x0))) << "\" height=\"" << num(h)
          << "\" fill=\"#eeeeee\"/>\n";
    }
    // Grid and ticks.
    for (double y : yt) {
      out << "<line x1=\"" << kLeftMargin << "\" x2=\"" << kLeftMargin + plot_w << "\" y1=\""
          << num(Y(y)) << "\" y2=\"" << num(Y(y)) << "\" stroke=\"#dddddd\" stroke-width=\"1\"/>\n";
      out << "<text x=\"" << kLeftMargin - 6 << "\" y=\"" << num(Y(y) + 4)
          << "\" text-anchor=\"end\" font-size=\"11\">" << tickLabel(y, ystep) << "</text>\n";
    }
    for (double x : xt) {
      if (x < x0 - 1e-9 * xstep || x > x1 + 1e-9 * xstep) continue;
      out << "<line x1=\"" << num(X(x)) << "\" x2=\"" << num(X(x)) << "\" y1=\"" << num(top)
          << "\" y2=\"" << num(top + h) << "\" stroke=\"#eeeeee\" stroke-width=\"1\"/>\n";
      out << "<line x1=\"" << num(X(x)) << "\" x2=\"" << num(X(x)) << "\" y1=\"" << num(top + h)
          << "\" y2=\"" << num(top + h + 5) << "\" stroke=\"black\"/>\n";
      out << "<text x=\"" << num(X(x)) << "\" y=\"" << num(top + h + 18)
          << "\" text-anchor=\"middle\" font-size=\"11\">" << tickLabel(x, xstep) << "</text>\n";
    }
    if (y0 < 0.0 && y1 > 0.0) {
      out << "<line x1=\"" << kLeftMargin << "\" x2=\"" << kLeftMargin + plot_w << "\" y1=\""
          << num(Y(0.0)) << "\" y2=\"" << num(Y(0.0))
          << "\" stroke=\"#888888\" stroke-width=\"1\"/>\n";
    }
    for (double v : p.vertical_lines) {
      out << "<line x1=\"" << num(X(v)) << "\" x2=\"" << num(X(v)) << "\" y1=\"" << num(top)
          << "\" y2=\"" << num(top + h)
          << "\" stroke=\"#555555\" stroke-width=\"1\" stroke-dasharray=\"2,3\"/>\n";
    }
    // Curves, clipped to the panel.
    out << "<clipPath id=\"clip" << k << "\"><rect x=\"" << kLeftMargin << "\" y=\"" << num(top)
        << "\" width=\"" << plot_w << "\" height=\"" << num(h) << "\"/></clipPath>\n";
    for (const Series& s : p.series) {
      out << "<polyline clip-path=\"url(#clip" << k << ")\" fill=\"none\" stroke=\"" << s.color
          << "\" stroke-width=\"1.8\"" << (s.dashed ? " stroke-dasharray=\"7,4\"" : "")
          << " points=\"";
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        out << num(X(s.x[i])) << "," << num(Y(s.y[i])) << " ";
      }
      out << "\"/>\n";
    }
    // Frame and y label.
    out << "<rect x=\"" << kLeftMargin << "\" y=\"" << num(top) << "\" width=\"" << plot_w
        << "\" height=\"" << num(h) << "\" fill=\"none\" stroke=\"black\"/>\n";
    const double ly = top + h / 2;
    out << "<text x=\"18\" y=\"" << num(ly) << "\" text-anchor=\"middle\" font-size=\"12\" "
        << "transform=\"rotate(-90 18 " << num(ly) << ")\">" << escapeXml(p.y_label) << "</text>\n";
    // Legend.
    double ly0 = top + 10;
    const double lx = kLeftMargin + plot_w + 14;
    for (const Series& s : p.series) {
      out << "<line x1=\"" << num(lx) << "\" x2=\"" << num(lx + 30) << "\" y1=\"" << num(ly0)
          << "\" y2=\"" << num(ly0) << "\" stroke=\"" << s.color << "\" stroke-width=\"1.8\""
          << (s.dashed ? " stroke-dasharray=\"7,4\"" : "") << "/>\n";
      out << "<text x=\"" << num(lx + 36) << "\" y=\"" << num(ly0 + 4) << "\" font-size=\"11\">"
          << escapeXml(s.label) << "</text>\n";
      ly0 += 18;
    }
    if (!p.bands.empty() && !p.band_label.empty()) {
      out << "<rect x=\"" << num(lx) << "\" y=\"" << num(ly0 - 6) << "\" width=\"30\" "
          << "height=\"12\" fill=\"#eeeeee\" stroke=\"#cccccc\"/>\n";
      out << "<text x=\"" << num(lx + 36) << "\" y=\"" << num(ly0 + 4) << "\" font-size=\"11\">"
          << escapeXml(p.band_label) << "</text>\n";
      ly0 += 18;
    }
    if (!p.vertical_lines.empty()) {
      out << "<line x1=\"" << num(lx) << "\" x2=\"" << num(lx + 30) << "\" y1=\"" << num(ly0)
          << "\" y2=\"" << num(ly0) << "\" stroke=\"#555555\" stroke-dasharray=\"2,3\"/>\n";
      out << "<text x=\"" << num(lx + 36) << "\" y=\"" << num(ly0 + 4)
          << "\" font-size=\"11\">take-off</text>\n";
    }
    out << "</g>\n";
  }
  const double bottom = kTopMargin + n * (fig.panel_height + kPanelGap) - kPanelGap + 16;
  out << "<text x=\"" << kLeftMargin + plot_w / 2 << "\" y=\"" << num(bottom + 40)
      << "\" text-anchor=\"middle\" font-size=\"12\">" << escapeXml(fig.x_label) << "</text>\n";
  out << "</svg>\n";
  return out.str();
}

Canvas::Canvas(double x0, double x1, double z0, double z1, double scale, int margin)
    : x0_(x0), z1_(z1), scale_(scale), margin_(margin) {
  width_ = static_cast<int>(std::ceil((x1 - x0) * scale)) + 2 * margin;
  height_ = static_cast<int>(std::ceil((z1 - z0) * scale)) + 2 * margin;
}

double Canvas::px(double x) const { return margin_ + (x - x0_) * scale_; }
double Canvas::py(double z) const { return margin_ + (z1_ - z) * scale_; }

void Canvas::line(double xa, double za, double xb, double zb, const std::string& color,
                  double width, bool dashed, double opacity) {
  linePx(px(xa), py(za), px(xb), py(zb), color, width, dashed, opacity);
}

void Canvas::polyline(const std::vector<double>& x, const std::vector<double>& z,
                      const std::string& color, double width, bool dashed, double opacity) {
  std::string points;
  for (std::size_t i = 0; i < x.size() && i < z.size(); ++i) {
    if (i > 0) points += ' ';
    points += num(px(x[i]));
    points += ',';
    points += num(py(z[i]));
  }
  body_ += "<polyline points=\"" + points + "\" fill=\"none\" stroke=\"" + color +
           "\" stroke-width=\"" + num(width) + "\" stroke-linecap=\"round\"" +
           " stroke-linejoin=\"round\"" + (dashed ? " stroke-dasharray=\"6,4\"" : "") +
           (opacity < 1.0 ? " stroke-opacity=\"" + num(opacity) + "\"" : std::string()) + "/>\n";
}

void Canvas::linePx(double xa, double ya, double xb, double yb, const std::string& color,
                    double width, bool dashed, double opacity) {
  body_ += "<line x1=\"" + num(xa) + "\" y1=\"" + num(ya) + "\" x2=\"" + num(xb) + "\" y2=\"" +
           num(yb) + "\" stroke=\"" + color + "\" stroke-width=\"" + num(width) +
           "\" stroke-linecap=\"round\"" + (dashed ? " stroke-dasharray=\"6,4\"" : "") +
           (opacity < 1.0 ? " stroke-opacity=\"" + num(opacity) + "\"" : std::string()) + "/>\n";
}

void Canvas::circle(double x, double z, double radius_px, const std::string& fill, double opacity) {
  body_ += "<circle cx=\"" + num(px(x)) + "\" cy=\"" + num(py(z)) + "\" r=\"" + num(radius_px) +
           "\" fill=\"" + fill + "\"" +
           (opacity < 1.0 ? " fill-opacity=\"" + num(opacity) + "\"" : std::string()) + "/>\n";
}

void Canvas::text(double x, double z, const std::string& s, int size, const std::string& anchor,
                  double dz_px) {
  textPx(px(x), py(z) + dz_px, s, size, anchor);
}

void Canvas::textPx(double x, double y, const std::string& s, int size, const std::string& anchor,
                    const std::string& weight) {
  body_ += "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"" + std::to_string(size) +
           "\" text-anchor=\"" + anchor + "\" font-weight=\"" + weight + "\">" + escapeXml(s) +
           "</text>\n";
}

std::string Canvas::svg() const {
  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width_ << "\" height=\"" << height_
      << "\" viewBox=\"0 0 " << width_ << " " << height_ << "\" " << kFont << ">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << body_ << "</svg>\n";
  return out.str();
}

}  // namespace gaitopt::api
