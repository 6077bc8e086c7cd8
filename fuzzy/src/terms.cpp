#include "frameplan/fuzzy/terms.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <numbers>

#include "text.h"

namespace frameplan::fuzzy {
namespace {

struct ShapeInfo {
  TermShape shape;
  std::string_view name;
  int parameters;
  bool linear;
};

constexpr std::array<ShapeInfo, kTermShapeCount> kShapes = {{
    {TermShape::kTriangle, "Triangle", 3, true},
    {TermShape::kTrapezoid, "Trapezoid", 4, true},
    {TermShape::kRectangle, "Rectangle", 2, true},
    {TermShape::kRamp, "Ramp", 2, true},
    {TermShape::kGaussian, "Gaussian", 2, false},
    {TermShape::kGaussianProduct, "GaussianProduct", 4, false},
    {TermShape::kBell, "Bell", 3, false},
    {TermShape::kSigmoid, "Sigmoid", 2, false},
    {TermShape::kSigmoidDifference, "SigmoidDifference", 4, false},
    {TermShape::kSigmoidProduct, "SigmoidProduct", 4, false},
    {TermShape::kSShape, "SShape", 2, false},
    {TermShape::kZShape, "ZShape", 2, false},
    {TermShape::kPiShape, "PiShape", 4, false},
    {TermShape::kCosine, "Cosine", 2, false},
    {TermShape::kConcave, "Concave", 2, false},
    {TermShape::kSpike, "Spike", 2, false},
    {TermShape::kDiscrete, "Discrete", -1, true},
    {TermShape::kSingleton, "Singleton", 1, false},
}};

double sshape(double start, double end, double x) {
  if (x <= start) return 0.0;
  if (x <= 0.5 * (start + end)) {
    const double t = (x - start) / (end - start);
    return 2.0 * t * t;
  }
  if (x < end) {
    const double t = (x - end) / (end - start);
    return 1.0 - 2.0 * t * t;
  }
  return 1.0;
}

double zshape(double start, double end, double x) {
  if (x <= start) return 1.0;
  if (x <= 0.5 * (start + end)) {
    const double t = (x - start) / (end - start);
    return 1.0 - 2.0 * t * t;
  }
  if (x < end) {
    const double t = (x - end) / (end - start);
    return 2.0 * t * t;
  }
  return 0.0;
}

double logistic(double slope, double center, double x) {
  return 1.0 / (1.0 + std::exp(-slope * (x - center)));
}

}  // namespace

std::string_view shape_name(TermShape shape) {
  return kShapes[static_cast<std::size_t>(shape)].name;
}

int shape_parameter_count(TermShape shape) {
  return kShapes[static_cast<std::size_t>(shape)].parameters;
}

bool is_piecewise_linear(TermShape shape) {
  return kShapes[static_cast<std::size_t>(shape)].linear;
}

std::optional<TermShape> shape_from_name(std::string_view name, std::vector<int>* reorder) {
  if (reorder != nullptr) reorder->clear();
  for (const ShapeInfo& info : kShapes) {
    if (info.shape == TermShape::kDiscrete || info.shape == TermShape::kSingleton) continue;
    if (iequals(name, info.name)) return info.shape;
  }
  // jFuzzyLogic's names.
  if (iequals(name, "trian")) return TermShape::kTriangle;
  if (iequals(name, "trape")) return TermShape::kTrapezoid;
  if (iequals(name, "gauss")) return TermShape::kGaussian;
  if (iequals(name, "gbell")) {  // gbell a b mean: width a, slope b, center mean
    if (reorder != nullptr) *reorder = {2, 0, 1};
    return TermShape::kBell;
  }
  if (iequals(name, "sigm")) {  // sigm gain center
    if (reorder != nullptr) *reorder = {1, 0};
    return TermShape::kSigmoid;
  }
  return std::nullopt;
}

std::string check_term(const Term& term) {
  const auto& p = term.parameters;
  const int expected = shape_parameter_count(term.shape);
  const std::string shape(shape_name(term.shape));
  if (expected >= 0 && static_cast<int>(p.size()) != expected) {
    return shape + " takes " + std::to_string(expected) + " parameters (and an optional height), got " +
           std::to_string(p.size());
  }
  if (!(term.height >= 0.0 && term.height <= 1.0)) return "height must lie in [0, 1]";
  for (double v : p) {
    if (std::isnan(v)) return "parameters must not be nan";
  }
  const auto finite = [&](std::initializer_list<std::size_t> indices) {
    for (std::size_t i : indices) {
      if (!std::isfinite(p[i])) return false;
    }
    return true;
  };
  const auto ordered = [&](std::size_t count) {
    for (std::size_t i = 1; i < count; ++i) {
      if (p[i] < p[i - 1]) return false;
    }
    return true;
  };
  switch (term.shape) {
    case TermShape::kTriangle:
      if (!ordered(3)) return "Triangle vertices must be in order a <= b <= c";
      if (!std::isfinite(p[1])) return "Triangle peak must be finite";
      break;
    case TermShape::kTrapezoid:
      if (!ordered(4)) return "Trapezoid vertices must be in order a <= b <= c <= d";
      if (!std::isfinite(p[1]) && !std::isfinite(p[2])) return "Trapezoid top must not be all infinite";
      break;
    case TermShape::kRectangle:
      if (!ordered(2)) return "Rectangle needs start <= end";
      break;
    case TermShape::kRamp:
      if (!finite({0, 1})) return "Ramp ends must be finite";
      break;
    case TermShape::kGaussian:
      if (!finite({0, 1}) || !(p[1] > 0.0)) return "Gaussian needs a finite mean and sd > 0";
      break;
    case TermShape::kGaussianProduct:
      if (!finite({0, 1, 2, 3}) || !(p[1] > 0.0) || !(p[3] > 0.0))
        return "GaussianProduct needs finite parameters and both sd > 0";
      break;
    case TermShape::kBell:
      if (!finite({0, 1, 2}) || p[1] == 0.0) return "Bell needs finite parameters and width != 0";
      break;
    case TermShape::kSShape:
    case TermShape::kZShape:
      if (!finite({0, 1}) || !ordered(2)) return shape + " needs finite start <= end";
      break;
    case TermShape::kPiShape:
      if (!finite({0, 1, 2, 3}) || !ordered(4))
        return "PiShape needs finite bottomLeft <= topLeft <= topRight <= bottomRight";
      break;
    case TermShape::kCosine:
    case TermShape::kSpike:
      if (!finite({0, 1}) || !(p[1] > 0.0)) return shape + " needs a finite center and width > 0";
      break;
    case TermShape::kDiscrete: {
      if (p.size() < 2 || p.size() % 2 != 0) return "a point list needs (x, y) pairs";
      for (std::size_t i = 0; i < p.size(); i += 2) {
        if (!std::isfinite(p[i])) return "point list x values must be finite";
        if (i >= 2 && p[i] < p[i - 2]) return "point list x values must be in non-decreasing order";
        if (!(p[i + 1] >= 0.0 && p[i + 1] <= 1.0)) return "point list memberships must lie in [0, 1]";
      }
      break;
    }
    case TermShape::kSingleton:
      if (!finite({0})) return "a singleton needs a finite position";
      break;
    default:
      if (!std::all_of(p.begin(), p.end(), [](double v) { return std::isfinite(v); }))
        return shape + " parameters must be finite";
      break;
  }
  return {};
}

double membership(TermShape shape, const double* p, std::size_t count, double h, double x) {
  if (std::isnan(x)) return 0.0;
  switch (shape) {
    case TermShape::kTriangle: {
      const double a = p[0], b = p[1], c = p[2];
      if (x < a || x > c) return 0.0;
      if (x == b) return h;
      if (x < b) return a == -INFINITY ? h : h * (x - a) / (b - a);
      return c == INFINITY ? h : h * (c - x) / (c - b);
    }
    case TermShape::kTrapezoid: {
      const double a = p[0], b = p[1], c = p[2], d = p[3];
      if (x < a || x > d) return 0.0;
      if (x < b) return a == -INFINITY ? h : h * std::min(1.0, (x - a) / (b - a));
      if (x <= c) return h;
      if (x < d) return d == INFINITY ? h : h * (d - x) / (d - c);
      return d == INFINITY ? h : 0.0;
    }
    case TermShape::kRectangle:
      return (x >= p[0] && x <= p[1]) ? h : 0.0;
    case TermShape::kRamp: {
      const double s = p[0], e = p[1];
      if (s == e) return 0.0;
      if (s < e) {
        if (x <= s) return 0.0;
        if (x >= e) return h;
        return h * (x - s) / (e - s);
      }
      if (x >= s) return 0.0;
      if (x <= e) return h;
      return h * (s - x) / (s - e);
    }
    case TermShape::kGaussian: {
      const double z = (x - p[0]) / p[1];
      return h * std::exp(-0.5 * z * z);
    }
    case TermShape::kGaussianProduct: {
      double a = 1.0, b = 1.0;
      if (x < p[0]) {
        const double z = (x - p[0]) / p[1];
        a = std::exp(-0.5 * z * z);
      }
      if (x > p[2]) {
        const double z = (x - p[2]) / p[3];
        b = std::exp(-0.5 * z * z);
      }
      return h * a * b;
    }
    case TermShape::kBell:
      return h / (1.0 + std::pow(std::abs((x - p[0]) / p[1]), 2.0 * p[2]));
    case TermShape::kSigmoid:
      return h * logistic(p[1], p[0], x);
    case TermShape::kSigmoidDifference:
      return h * std::abs(logistic(p[1], p[0], x) - logistic(p[2], p[3], x));
    case TermShape::kSigmoidProduct:
      return h * logistic(p[1], p[0], x) * logistic(p[2], p[3], x);
    case TermShape::kSShape:
      return h * sshape(p[0], p[1], x);
    case TermShape::kZShape:
      return h * zshape(p[0], p[1], x);
    case TermShape::kPiShape:
      return h * sshape(p[0], p[1], x) * zshape(p[2], p[3], x);
    case TermShape::kCosine: {
      const double c = p[0], w = p[1];
      if (x < c - 0.5 * w || x > c + 0.5 * w) return 0.0;
      return h * 0.5 * (1.0 + std::cos(2.0 / w * std::numbers::pi * (x - c)));
    }
    case TermShape::kConcave: {
      const double i = p[0], e = p[1];
      if (i <= e) return x < e ? h * (e - i) / (2.0 * e - i - x) : h;
      return x > e ? h * (i - e) / (-2.0 * e + i + x) : h;
    }
    case TermShape::kSpike:
      return h * std::exp(-std::abs(10.0 / p[1] * (x - p[0])));
    case TermShape::kDiscrete: {
      if (count < 2) return 0.0;
      if (x <= p[0]) return h * p[1];
      if (x >= p[count - 2]) return h * p[count - 1];
      // Binary search for the segment [x_i, x_{i+1}] with x_i <= x < x_{i+1}.
      std::size_t lo = 0, hi = count / 2 - 1;  // point indices
      while (hi - lo > 1) {
        const std::size_t mid = (lo + hi) / 2;
        if (p[2 * mid] <= x) lo = mid; else hi = mid;
      }
      const double x0 = p[2 * lo], y0 = p[2 * lo + 1], x1 = p[2 * hi], y1 = p[2 * hi + 1];
      if (x1 == x0) return h * y1;
      return h * (y0 + (y1 - y0) * (x - x0) / (x1 - x0));
    }
    case TermShape::kSingleton:
      return x == p[0] ? h : 0.0;
  }
  return 0.0;
}

std::vector<double> term_vertices(const Term& term) {
  const auto& p = term.parameters;
  const double h = term.height;
  switch (term.shape) {
    // Infinite x (shoulders) are kept; the engine clips vertices to the variable's range.
    case TermShape::kTriangle:
      return {p[0], 0.0, p[1], h, p[2], 0.0};
    case TermShape::kTrapezoid:
      return {p[0], 0.0, p[1], h, p[2], h, p[3], 0.0};
    case TermShape::kRectangle:
      return {p[0], 0.0, p[0], h, p[1], h, p[1], 0.0};
    case TermShape::kRamp:
      if (p[0] == p[1]) return {p[0], 0.0};
      if (p[0] < p[1]) return {p[0], 0.0, p[1], h};
      return {p[1], h, p[0], 0.0};
    case TermShape::kDiscrete: {
      std::vector<double> v(p);
      for (std::size_t i = 1; i < v.size(); i += 2) v[i] *= h;
      return v;
    }
    default:
      return {};
  }
}

}  // namespace frameplan::fuzzy
