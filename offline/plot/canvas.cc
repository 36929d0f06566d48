#include "offline/plot/canvas.h"

#include <cairo-svg.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>
#include <stdexcept>

#include "offline/common/atomic_file.h"

namespace acas::offline::plot {

namespace {

constexpr int kMaxSide = 16384;

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<std::vector<unsigned char>*>(closure);
  out->insert(out->end(), data, data + length);
  return CAIRO_STATUS_SUCCESS;
}

void set_colour(cairo_t* cr, Rgb c) {
  cairo_set_source_rgb(cr, c.r, c.g, c.b);
}

void select_font(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

}  // namespace

ImageFormat image_format_for(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".png") {
    return ImageFormat::kPng;
  }
  if (ext == ".svg") {
    return ImageFormat::kSvg;
  }
  throw std::invalid_argument(path.string() + ": unknown image type '" + ext +
                              "'; name the output file .png or .svg");
}

Canvas::Canvas(std::filesystem::path path, int width, int height)
    : path_(std::move(path)), format_(image_format_for(path_)), width_(width), height_(height) {
  if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide) {
    throw std::invalid_argument(path_.string() + ": image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is outside 1.." +
                                std::to_string(kMaxSide));
  }
  if (format_ == ImageFormat::kPng) {
    surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  } else {
    surface_ = cairo_svg_surface_create_for_stream(append_bytes, &svg_bytes_, width, height);
  }
  cr_ = cairo_create(surface_);
  if (cairo_status(cr_) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_status(cr_));
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
    throw std::runtime_error(path_.string() + ": cannot create a cairo surface: " + why);
  }
  fill_rect({0.0, 0.0, static_cast<double>(width), static_cast<double>(height)}, rgb_hex(0xFFFFFF));
}

Canvas::~Canvas() {
  if (cr_ != nullptr) {
    cairo_destroy(cr_);
  }
  if (surface_ != nullptr) {
    cairo_surface_destroy(surface_);
  }
}

void Canvas::fill_rect(const Rect& r, Rgb colour) {
  set_colour(cr_, colour);
  cairo_rectangle(cr_, r.x, r.y, r.w, r.h);
  cairo_fill(cr_);
}

void Canvas::stroke_rect(const Rect& r, Rgb colour, double line_width) {
  set_colour(cr_, colour);
  cairo_set_line_width(cr_, line_width);
  cairo_rectangle(cr_, r.x, r.y, r.w, r.h);
  cairo_stroke(cr_);
}

void Canvas::line(double x0, double y0, double x1, double y1, Rgb colour, double line_width,
                  bool dashed) {
  set_colour(cr_, colour);
  cairo_set_line_width(cr_, line_width);
  if (dashed) {
    const double dashes[] = {4.0, 3.0};
    cairo_set_dash(cr_, dashes, 2, 0.0);
  }
  cairo_move_to(cr_, x0, y0);
  cairo_line_to(cr_, x1, y1);
  cairo_stroke(cr_);
  cairo_set_dash(cr_, nullptr, 0, 0.0);
}

void Canvas::polyline(const std::vector<double>& xs, const std::vector<double>& ys, Rgb colour,
                      double line_width) {
  set_colour(cr_, colour);
  cairo_set_line_width(cr_, line_width);
  cairo_set_line_join(cr_, CAIRO_LINE_JOIN_ROUND);
  bool open = false;
  for (std::size_t i = 0; i < std::min(xs.size(), ys.size()); ++i) {
    if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) {
      open = false;
      continue;
    }
    if (open) {
      cairo_line_to(cr_, xs[i], ys[i]);
    } else {
      cairo_move_to(cr_, xs[i], ys[i]);
      open = true;
    }
  }
  cairo_stroke(cr_);
}

void Canvas::circle(double x, double y, double radius, Rgb fill) {
  set_colour(cr_, fill);
  cairo_new_sub_path(cr_);
  cairo_arc(cr_, x, y, radius, 0.0, 2.0 * std::numbers::pi);
  cairo_fill(cr_);
}

void Canvas::text(double x, double y, std::string_view s, const TextStyle& style) {
  const std::string str(s);
  select_font(cr_, style.size, style.bold);
  cairo_text_extents_t ext;
  cairo_text_extents(cr_, str.c_str(), &ext);
  // Vertical placement from the font's ascent/descent, not this string's ink, so that labels on
  // one row share a baseline whatever letters they have.
  cairo_font_extents_t font;
  cairo_font_extents(cr_, &font);
  double dx = 0.0;
  if (style.h == HAlign::kCenter) {
    dx = -ext.x_advance / 2.0;
  } else if (style.h == HAlign::kRight) {
    dx = -ext.x_advance;
  }
  double dy = font.ascent;  // kTop: the anchor is the top of the line
  if (style.v == VAlign::kMiddle) {
    dy = (font.ascent - font.descent) / 2.0;
  } else if (style.v == VAlign::kBottom) {
    dy = -font.descent;
  }
  cairo_save(cr_);
  cairo_translate(cr_, x, y);
  cairo_rotate(cr_, -style.angle_deg * std::numbers::pi / 180.0);
  set_colour(cr_, style.colour);
  cairo_move_to(cr_, dx, dy);
  cairo_show_text(cr_, str.c_str());
  cairo_restore(cr_);
}

double Canvas::text_width(std::string_view s, double size, bool bold) {
  const std::string str(s);
  select_font(cr_, size, bold);
  cairo_text_extents_t ext;
  cairo_text_extents(cr_, str.c_str(), &ext);
  return ext.x_advance;
}

void Canvas::save() {
  if (cr_ == nullptr) {
    throw std::logic_error(path_.string() + ": canvas already saved");
  }
  cairo_status_t status = cairo_status(cr_);
  cairo_destroy(cr_);
  cr_ = nullptr;
  std::vector<unsigned char> png_bytes;
  if (status == CAIRO_STATUS_SUCCESS) {
    if (format_ == ImageFormat::kPng) {
      cairo_surface_flush(surface_);
      status = cairo_surface_write_to_png_stream(surface_, append_bytes, &png_bytes);
    } else {
      // The SVG surface emits its document only when finished.
      cairo_surface_finish(surface_);
      status = cairo_surface_status(surface_);
    }
  }
  cairo_surface_destroy(surface_);
  surface_ = nullptr;
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(
        path_.string() + ": cairo could not render the image: " + cairo_status_to_string(status));
  }
  const std::vector<unsigned char>& bytes = format_ == ImageFormat::kPng ? png_bytes : svg_bytes_;
  write_file_atomically(path_, std::span<const std::byte>(
                                   reinterpret_cast<const std::byte*>(bytes.data()), bytes.size()));
}

void x_axis_title(Canvas& canvas, const Rect& area, std::string_view title, double size,
                  double gap) {
  canvas.text(area.x + area.w / 2.0, area.y + area.h + gap, title,
              {.size = size, .colour = kInk, .h = HAlign::kCenter, .v = VAlign::kTop});
}

void y_axis_title(Canvas& canvas, const Rect& area, std::string_view title, double size) {
  canvas.text(area.x - 62.0, area.y + area.h / 2.0, title,
              {.size = size,
               .colour = kInk,
               .h = HAlign::kCenter,
               .v = VAlign::kBottom,
               .angle_deg = 90.0});
}

std::vector<double> nice_ticks(double lo, double hi, int target, double* step_out) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi) || target < 1) {
    if (step_out != nullptr) {
      *step_out = 1.0;
    }
    if (std::isfinite(lo)) {
      ticks.push_back(lo);
    }
    return ticks;
  }
  const double raw = (hi - lo) / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) {
      break;
    }
  }
  // A little slack so that an end that is a multiple of the step is not lost to rounding.
  const double eps = step * 1e-9;
  for (double t = std::ceil((lo - eps) / step) * step; t <= hi + eps; t += step) {
    ticks.push_back(std::fabs(t) < eps ? 0.0 : t);
  }
  if (step_out != nullptr) {
    *step_out = step;
  }
  return ticks;
}

std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> ticks;
  if (!(lo > 0.0) || !(hi >= lo)) {
    return ticks;
  }
  for (double e = std::ceil(std::log10(lo) - 1e-9); e <= std::floor(std::log10(hi) + 1e-9);
       e += 1.0) {
    ticks.push_back(std::pow(10.0, e));
  }
  return ticks;
}

std::string tick_label(double value, double step) {
  char buf[32];
  const double a = std::fabs(value);
  if (a != 0.0 && (a >= 1e6 || a < 1e-3)) {
    std::snprintf(buf, sizeof buf, "%.0e", value);
    return buf;
  }
  int decimals = 0;
  if (step > 0.0 && step < 1.0) {
    decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  }
  std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, 6), value);
  return buf;
}

}  // namespace acas::offline::plot
