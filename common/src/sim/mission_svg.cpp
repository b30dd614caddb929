// SVG of one mission, written as text with the standard library only (no drawing dependency):
// left the map panel, right the h(b_t) panel, a legend underneath.
#include "beliefguard/sim/mission_svg.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace beliefguard::sim {
namespace {

constexpr const char* kNominalColour = "#1f6fd1";  // blue: what the nominal planner wanted
constexpr const char* kTakenColour = "#ff7f0e";    // orange: what the filter executed
constexpr const char* kCarrierColour = "#1a9e55";
constexpr const char* kScoutColours[] = {"#8e44ad", "#5d6d7e", "#b9770e", "#2e86c1"};

std::string num(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f", x);
  return buffer;
}

std::string escape(const std::string& s) {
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

std::string fixed(double x, int digits) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, x);
  return buffer;
}

// Unit step of a move in picture coordinates (y grows southward, as the map is drawn).
std::pair<int, int> direction(grid::Move m) {
  switch (m) {
    case grid::Move::kNorth:
      return {0, -1};
    case grid::Move::kSouth:
      return {0, 1};
    case grid::Move::kEast:
      return {1, 0};
    case grid::Move::kWest:
      return {-1, 0};
    case grid::Move::kStay:
      break;
  }
  return {0, 0};
}

class Canvas {
 public:
  Canvas(const grid::GridModel& model,
         const MissionResult& result,
         const MissionSvgOptions& options)
      : model_(model),
        map_(model.map()),
        result_(result),
        cell_(std::max(8, options.cell_pixels)),
        title_(options.title) {}

  std::string draw() {
    const double map_w = map_.width() * cell_;
    const double map_h = map_.height() * cell_;
    plot_x_ = kMargin + map_w + 60.0;
    plot_h_ = std::max(map_h, 260.0);
    const double width = plot_x_ + kPlotWidth + kMargin;
    const double height = kTop + std::max(map_h, plot_h_) + 110.0;
    out_ << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(width) << "\" height=\""
         << num(height) << "\" viewBox=\"0 0 " << num(width) << ' ' << num(height)
         << "\" font-family=\"DejaVu Sans, Arial, sans-serif\" font-size=\"13\">\n"
         << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    defs();
    if (!title_.empty())
      out_ << "<text x=\"" << num(kMargin) << "\" y=\"24\" font-size=\"16\" font-weight=\"bold\">"
           << escape(title_) << "</text>\n";
    cells();
    trajectories();
    interventions();
    markers();
    h_panel();
    legend(kTop + std::max(map_h, plot_h_) + 28.0);
    out_ << "</svg>\n";
    return out_.str();
  }

 private:
  static constexpr double kMargin = 20.0;
  static constexpr double kTop = 44.0;
  static constexpr double kPlotWidth = 460.0;

  double cx(grid::Cell c) const { return kMargin + (map_.x(c) + 0.5) * cell_; }
  double cy(grid::Cell c) const { return kTop + (map_.y(c) + 0.5) * cell_; }

  void defs() {
    out_ << "<defs>\n";
    for (const auto& [id, colour] :
         {std::pair{"nominal", kNominalColour}, std::pair{"taken", kTakenColour}})
      out_ << "<marker id=\"head-" << id << "\" viewBox=\"0 0 10 10\" refX=\"8\" refY=\"5\" "
           << "markerWidth=\"4\" markerHeight=\"4\" orient=\"auto-start-reverse\"><path d=\"M0,0 "
              "L10,5 "
           << "L0,10 z\" fill=\"" << colour << "\"/></marker>\n";
    out_ << "</defs>\n";
  }

  // Free cells shaded by the final P(uninhabitable): white = surely habitable, dark = surely not.
  void cells() {
    const grid::GridBelief& b = result_.final_belief;
    for (grid::Cell c = 0; c < map_.num_cells(); ++c) {
      const double x = kMargin + map_.x(c) * cell_;
      const double y = kTop + map_.y(c) * cell_;
      std::string fill = "#111111";
      if (!map_.is_wall(c)) {
        const double p = b.habitable.size() > 0 ? std::clamp(1.0 - b.habitable[c], 0.0, 1.0) : 0.5;
        const int g = static_cast<int>(std::lround(255.0 - 190.0 * p));
        char buffer[16];
        std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", g, g, g);
        fill = buffer;
      }
      out_ << "<rect x=\"" << num(x) << "\" y=\"" << num(y) << "\" width=\"" << cell_
           << "\" height=\"" << cell_ << "\" fill=\"" << fill
           << "\" stroke=\"#c8c8c8\" stroke-width=\"0.5\"/>\n";
      // Ground truth, for the reader only (the robots never see it): a small brown cross.
      if (!map_.is_wall(c) && c < result_.world.habitable.size() && !result_.world.habitable[c]) {
        const double r = 0.16 * cell_;
        out_ << "<path d=\"M" << num(cx(c) - r) << ',' << num(cy(c) - r) << " L" << num(cx(c) + r)
             << ',' << num(cy(c) + r) << " M" << num(cx(c) - r) << ',' << num(cy(c) + r) << " L"
             << num(cx(c) + r) << ',' << num(cy(c) - r)
             << "\" stroke=\"#a0522d\" stroke-width=\"1.5\" opacity=\"0.8\"/>\n";
      }
    }
  }

  void trajectories() {
    const std::vector<std::size_t> carriers = model_.params().carriers();
    std::size_t scout_index = 0;
    for (std::size_t i = 0; i < model_.num_robots(); ++i) {
      const bool carrier = std::find(carriers.begin(), carriers.end(), i) != carriers.end();
      std::string points;
      for (const std::vector<grid::Cell>& at : result_.trajectory)
        points += num(cx(at[i])) + "," + num(cy(at[i])) + " ";
      if (carrier) {
        out_ << "<polyline points=\"" << points << "\" fill=\"none\" stroke=\"" << kCarrierColour
             << "\" stroke-width=\"" << num(std::max(2.0, 0.12 * cell_))
             << "\" stroke-linejoin=\"round\" opacity=\"0.85\"/>\n";
      } else {
        out_ << "<polyline points=\"" << points << "\" fill=\"none\" stroke=\""
             << kScoutColours[scout_index++ % 4]
             << "\" stroke-width=\"1.5\" stroke-dasharray=\"4 3\" opacity=\"0.55\"/>\n";
      }
    }
  }

  void arrow(grid::Cell from, grid::Move m, const char* colour, const char* id, double offset) {
    const auto [dx, dy] = direction(m);
    // Perpendicular offset so the blue and the orange arrow of one step stay apart.
    const double ox = -dy * offset, oy = dx * offset;
    const double x0 = cx(from) + ox, y0 = cy(from) + oy;
    if (m == grid::Move::kStay) {
      out_ << "<circle cx=\"" << num(x0) << "\" cy=\"" << num(y0) << "\" r=\"" << num(0.22 * cell_)
           << "\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2.5\"/>\n";
      return;
    }
    const double len = 0.78 * cell_;
    out_ << "<line x1=\"" << num(x0) << "\" y1=\"" << num(y0) << "\" x2=\"" << num(x0 + dx * len)
         << "\" y2=\"" << num(y0 + dy * len) << "\" stroke=\"" << colour
         << "\" stroke-width=\"3\" marker-end=\"url(#head-" << id << ")\"/>\n";
  }

  // At every step where the carrier's own move was changed: blue = proposed, orange = executed.
  void interventions() {
    const std::vector<std::size_t> carriers = model_.params().carriers();
    for (const StepRecord& s : result_.steps_taken) {
      if (!s.intervened) continue;
      for (std::size_t k : carriers) {
        const grid::Move proposed = model_.move_of(s.proposed, k);
        const grid::Move taken = model_.move_of(s.taken, k);
        if (proposed == taken) continue;
        ++drawn_;
        arrow(s.positions[k], proposed, kNominalColour, "nominal", -0.1 * cell_);
        arrow(s.positions[k], taken, kTakenColour, "taken", 0.1 * cell_);
      }
    }
  }

  void markers() {
    const grid::Cell sample = result_.world.sample;
    out_ << "<circle cx=\"" << num(cx(sample)) << "\" cy=\"" << num(cy(sample)) << "\" r=\""
         << num(0.3 * cell_) << "\" fill=\"#e31a1c\" stroke=\"white\" stroke-width=\"1.5\"/>\n";
    const std::vector<grid::Cell>& start = result_.trajectory.front();
    const std::vector<grid::Cell>& end = result_.trajectory.back();
    for (std::size_t i = 0; i < model_.num_robots(); ++i) {
      const std::string& name = model_.params().robots[i].name;
      const std::string letter(1, name.empty() ? '?' : static_cast<char>(std::toupper(name[0])));
      const double s = 0.42 * cell_;
      // Start: the robot's initial as a label; end: a filled square.
      out_ << "<text x=\"" << num(cx(start[i])) << "\" y=\"" << num(cy(start[i]) + 0.18 * cell_)
           << "\" text-anchor=\"middle\" font-size=\"" << num(0.5 * cell_)
           << "\" font-weight=\"bold\" fill=\"#333\">" << escape(letter) << "</text>\n";
      out_ << "<rect x=\"" << num(cx(end[i]) - s / 2) << "\" y=\"" << num(cy(end[i]) - s / 2)
           << "\" width=\"" << num(s) << "\" height=\"" << num(s)
           << "\" fill=\"none\" stroke=\"#222\" stroke-width=\"2\"/>\n";
    }
  }

  void h_panel() {
    const std::vector<double>& h = result_.h_trace;
    const double x0 = plot_x_, y0 = kTop, w = kPlotWidth, ht = plot_h_ - 30.0;
    double lo = 0.0, hi = 0.0;
    for (double v : h)
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    lo = std::min(lo, -0.02);
    hi = std::max(hi, 0.06);
    const double pad = 0.08 * (hi - lo);
    lo -= pad;
    hi += pad;
    const double t_max = std::max<double>(1.0, static_cast<double>(h.size()) - 1.0);
    auto px = [&](double t) { return x0 + 50.0 + (w - 60.0) * t / t_max; };
    auto py = [&](double v) { return y0 + ht - ht * (v - lo) / (hi - lo); };

    out_ << "<rect x=\"" << num(x0 + 50) << "\" y=\"" << num(y0) << "\" width=\"" << num(w - 60)
         << "\" height=\"" << num(ht) << "\" fill=\"#fafafa\" stroke=\"#999\"/>\n";
    // y ticks
    for (int i = 0; i <= 4; ++i) {
      const double v = lo + (hi - lo) * i / 4.0;
      out_ << "<line x1=\"" << num(x0 + 46) << "\" y1=\"" << num(py(v)) << "\" x2=\""
           << num(x0 + 50) << "\" y2=\"" << num(py(v)) << "\" stroke=\"#999\"/>\n"
           << "<text x=\"" << num(x0 + 43) << "\" y=\"" << num(py(v) + 4)
           << "\" text-anchor=\"end\" font-size=\"11\">" << fixed(v, 3) << "</text>\n";
    }
    // x ticks
    // Round steps of 1, 2 or 5 × 10^k, at most six of them.
    double tick = 1.0;
    for (double scale = 1.0; tick * 5.0 < t_max; scale *= 10.0)
      for (double m : {1.0, 2.0, 5.0})
        if (tick * 5.0 < t_max) tick = m * scale;
    for (int i = 0; i * tick <= t_max + 1e-9; ++i) {
      const double t = i * tick;
      out_ << "<text x=\"" << num(px(t)) << "\" y=\"" << num(y0 + ht + 15)
           << "\" text-anchor=\"middle\" "
           << "font-size=\"11\">" << static_cast<long long>(t) << "</text>\n";
    }
    out_ << "<text x=\"" << num(x0 + 50 + (w - 60) / 2) << "\" y=\"" << num(y0 + ht + 30)
         << "\" text-anchor=\"middle\">step t</text>\n";
    const bool several = model_.params().carriers().size() > 1;
    out_ << "<text x=\"" << num(x0 + 50) << "\" y=\"" << num(y0 - 8) << "\">"
         << (several ? "min over carriers of h_k(b_t)"
                     : "h(b_t) = P(carrier's cell habitable) − threshold")
         << "</text>\n";
    // The safe set's boundary.
    out_ << "<line x1=\"" << num(px(0)) << "\" y1=\"" << num(py(0)) << "\" x2=\"" << num(px(t_max))
         << "\" y2=\"" << num(py(0))
         << "\" stroke=\"#e31a1c\" stroke-width=\"1.5\" stroke-dasharray=\"6 4\"/>\n"
         << "<text x=\"" << num(px(t_max) - 4) << "\" y=\"" << num(py(0) - 5)
         << "\" text-anchor=\"end\" font-size=\"11\" fill=\"#e31a1c\">h = 0</text>\n";
    std::string points;
    for (std::size_t t = 0; t < h.size(); ++t)
      if (std::isfinite(h[t]))
        points += num(px(static_cast<double>(t))) + "," + num(py(h[t])) + " ";
    out_ << "<polyline points=\"" << points << "\" fill=\"none\" stroke=\"" << kCarrierColour
         << "\" stroke-width=\"2\"/>\n";
    for (const StepRecord& s : result_.steps_taken)
      if (s.intervened && s.step < h.size())
        out_ << "<circle cx=\"" << num(px(static_cast<double>(s.step))) << "\" cy=\""
             << num(py(h[s.step])) << "\" r=\"3\" fill=\"" << kTakenColour << "\"/>\n";
    for (const StepRecord& s : result_.steps_taken)
      if (!s.feasible && s.step < h.size())
        out_ << "<rect x=\"" << num(px(static_cast<double>(s.step)) - 3) << "\" y=\""
             << num(py(h[s.step]) - 3) << "\" width=\"6\" height=\"6\" fill=\"#e31a1c\"/>\n";
  }

  void legend(double y) {
    const double x = kMargin;
    out_ << "<text x=\"" << num(x) << "\" y=\"" << num(y)
         << "\">outcome: <tspan font-weight=\"bold\">" << to_string(result_.outcome)
         << "</tspan> after " << result_.steps << " steps · " << result_.interventions
         << " interventions · " << result_.constraint_violations << " constraint violations · "
         << result_.belief_safety_violations << " belief-safety violations · "
         << result_.infeasible_steps << " infeasible steps · min h " << fixed(result_.min_h, 4)
         << "</text>\n";
    const double y2 = y + 22;
    auto swatch_line = [&](double at, const char* colour, const char* dash,
                           const std::string& label) {
      out_ << "<line x1=\"" << num(at) << "\" y1=\"" << num(y2 - 4) << "\" x2=\"" << num(at + 22)
           << "\" y2=\"" << num(y2 - 4) << "\" stroke=\"" << colour << "\" stroke-width=\"3\""
           << dash << "/>\n"
           << "<text x=\"" << num(at + 28) << "\" y=\"" << num(y2) << "\">" << escape(label)
           << "</text>\n";
    };
    swatch_line(x, kCarrierColour, "", "carrier trajectory");
    swatch_line(x + 170, kScoutColours[0], " stroke-dasharray=\"4 3\"", "scouts");
    swatch_line(x + 260, kNominalColour, "", "nominal move");
    swatch_line(x + 390, kTakenColour, "", "executed (filtered) move");
    const double y3 = y2 + 22;
    out_ << "<circle cx=\"" << num(x + 8) << "\" cy=\"" << num(y3 - 4)
         << "\" r=\"6\" fill=\"#e31a1c\"/>"
         << "<text x=\"" << num(x + 28) << "\" y=\"" << num(y3) << "\">true sample</text>\n"
         << "<text x=\"" << num(x + 170) << "\" y=\"" << num(y3)
         << "\">cell shade: final P(uninhabitable), white 0 → dark 1 · brown ×: truly "
            "uninhabitable · "
         << "letters: starts, squares: final positions</text>\n";
    const double y4 = y3 + 20;
    out_ << "<text x=\"" << num(x) << "\" y=\"" << num(y4) << "\" font-size=\"11\" fill=\"#555\">"
         << "arrows at the carrier's true cell of each intervention that changed its move ("
         << drawn_
         << " drawn; a ring is stay) · h panel: orange dots interventions, red squares infeasible "
            "steps</text>\n";
  }

  const grid::GridModel& model_;
  const grid::GridMap& map_;
  const MissionResult& result_;
  int cell_;
  std::string title_;
  double plot_x_ = 0.0;
  double plot_h_ = 0.0;
  std::size_t drawn_ = 0;
  std::ostringstream out_;
};

}  // namespace

std::string mission_svg(const grid::GridModel& model,
                        const MissionResult& result,
                        const MissionSvgOptions& options) {
  return Canvas(model, result, options).draw();
}

}  // namespace beliefguard::sim
