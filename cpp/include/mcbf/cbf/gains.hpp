#pragma once
// Linear gains of a high-order control barrier function, in the two forms the paper mixes up.
//
// Nested (Section III, eq. 17, the default): m^0 = h, m^j = ṁ^(j−1) + k_j m^(j−1), j = 1..r, with
// linear class-K functions α_j(s) = k_j s, k_j > 0. Then m^r = (d/dt + k_1)…(d/dt + k_r) h, whose
// characteristic polynomial Π (s + k_j) has the real negative roots −k_j: Theorem 2 applies, given
// the state starts in every level set m^j >= 0, j < r. K1 = [1, 2, 2] expands to [4, 8, 5].
//
// Coefficients (eq. 27/28): h^(r) + Σ_{j<r} c_j h^(j) >= 0 with c given directly. Equivalent to
// nested gains only when s^r + Σ c_j s^j has real negative roots; the paper's K1 = [1, 2, 2] read
// this way is s³ + 2s² + 2s + 1 = (s + 1)(s² + s + 1), complex roots, outside Theorem 2 (and in
// closed loop it lets the tractor into the 4.6 m safety disc, docs/paper-notes.md).
//
// Configuration-time only (std::vector, exceptions); the filter copies the expanded coefficients
// into fixed-size storage at construction.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace mcbf {

/// The linear gains of one barrier of relative degree r = size of the gain vector.
class Gains {
 public:
  enum class Form : int { kNested = 0, kCoefficients = 1 };

  /// Per-level class-K gains k_1..k_r (all finite and > 0), m^j = ṁ^(j−1) + k_j m^(j−1).
  static Gains nested(std::vector<double> k, const std::string& key = "gains") {
    check_size(k, key);
    for (std::size_t j = 0; j < k.size(); ++j)
      if (!(std::isfinite(k[j]) && k[j] > 0))
        throw std::invalid_argument(key + ".nested[" + std::to_string(j) + "] = " + std::to_string(k[j]) +
                                    ": a class-K gain must be a finite number > 0");
    return Gains(Form::kNested, std::move(k));
  }

  /// Raw coefficients c_0..c_(r−1) of h^(r) + Σ c_j h^(j) >= 0 (finite; any sign is accepted,
  /// but theorem_backed() is false unless the polynomial has only real negative roots).
  static Gains coefficients(std::vector<double> c, const std::string& key = "gains") {
    check_size(c, key);
    for (std::size_t j = 0; j < c.size(); ++j)
      if (!std::isfinite(c[j]))
        throw std::invalid_argument(key + ".coefficients[" + std::to_string(j) + "] = " + std::to_string(c[j]) +
                                    ": expected a finite number");
    return Gains(Form::kCoefficients, std::move(c));
  }

  Form form() const { return form_; }
  /// The relative degree these gains are for.
  int degree() const { return static_cast<int>(values_.size()); }
  /// The numbers as given (k_j for nested, c_j for coefficients).
  const std::vector<double>& values() const { return values_; }

  /// Monic characteristic polynomial s^r + Σ c_j s^j: returns c_0..c_(r−1).
  std::vector<double> coefficients() const {
    if (form_ == Form::kCoefficients) return values_;
    return expand(values_);
  }

  /// Roots of the characteristic polynomial (exact −k_j for the nested form).
  std::vector<std::complex<double>> roots() const {
    std::vector<std::complex<double>> r;
    if (form_ == Form::kNested) {
      for (double k : values_) r.emplace_back(-k, 0.0);
      return r;
    }
    const int n = degree();
    Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
    for (int i = 1; i < n; ++i) companion(i, i - 1) = 1.0;
    for (int i = 0; i < n; ++i) companion(i, n - 1) = -values_[i];
    Eigen::EigenSolver<Eigen::MatrixXd> es(companion, false);
    for (int i = 0; i < n; ++i) r.push_back(es.eigenvalues()[i]);
    std::sort(r.begin(), r.end(), [](auto a, auto b) { return a.real() > b.real(); });
    return r;
  }

  /// True when every root is real and negative: the gains are a nested class-K chain and
  /// Theorem 2 covers them. For the coefficient form this is decided numerically: a root counts
  /// as real when |Im| <= 1e-4·max(1, |root|) (repeated real roots come out of the companion
  /// matrix with imaginary parts of order ε^(1/r)).
  bool theorem_backed() const {
    if (form_ == Form::kNested) return true;
    for (const auto& z : roots())
      if (!(z.real() < 0.0) || std::abs(z.imag()) > 1e-4 * std::max(1.0, std::abs(z))) return false;
    return true;
  }

  /// The per-level gains k_1..k_r defining the level sets m^j: as given for the nested form, the
  /// negated roots in increasing order for coefficients with real negative roots, empty otherwise.
  std::vector<double> level_gains() const {
    if (form_ == Form::kNested) return values_;
    if (!theorem_backed()) return {};
    std::vector<double> k;
    for (const auto& z : roots()) k.push_back(-z.real());
    std::sort(k.begin(), k.end());
    return k;
  }

  /// Coefficients of m^j in terms of h, ḣ, …: row j holds the monic expansion of
  /// Π_{l<=j} (s + k_l) (length j + 1, the last entry 1), for j = 0..r−1. Empty when the level
  /// sets are undefined (coefficients without real negative roots).
  std::vector<std::vector<double>> level_coefficients() const {
    std::vector<std::vector<double>> rows;
    const std::vector<double> k = level_gains();
    if (k.empty()) return rows;
    std::vector<double> p{1.0};
    rows.push_back(p);
    for (int j = 0; j + 1 < degree(); ++j) {
      p = multiply_linear(p, k[j]);
      rows.push_back(p);
    }
    return rows;
  }

  /// One line for logs and warnings, e.g. "nested [1, 2, 2] = coefficients [4, 8, 5]".
  std::string describe() const {
    std::ostringstream s;
    s << (form_ == Form::kNested ? "nested " : "coefficients ") << list(values_);
    if (form_ == Form::kNested) s << " = coefficients " << list(coefficients());
    if (!theorem_backed()) {
      s << " (roots";
      for (const auto& z : roots()) s << " " << z.real() << (z.imag() >= 0 ? "+" : "") << z.imag() << "i";
      s << ": not all real and negative, Theorem 2 does not apply)";
    }
    return s.str();
  }

  /// Expands nested gains k_1..k_r into the coefficients c_0..c_(r−1) of Π (s + k_j).
  static std::vector<double> expand(const std::vector<double>& k) {
    std::vector<double> p{1.0};
    for (double kj : k) p = multiply_linear(p, kj);
    p.pop_back();  // the leading 1
    return p;
  }

 private:
  Gains(Form form, std::vector<double> values) : form_(form), values_(std::move(values)) {}

  static void check_size(const std::vector<double>& v, const std::string& key) {
    if (v.empty() || v.size() > 8)
      throw std::invalid_argument(key + ": " + std::to_string(v.size()) +
                                  " gains given, expected one per relative-degree level (1 to 8)");
  }
  /// p(s)·(s + k), coefficients in increasing powers.
  static std::vector<double> multiply_linear(const std::vector<double>& p, double k) {
    std::vector<double> r(p.size() + 1, 0.0);
    for (std::size_t i = 0; i < p.size(); ++i) {
      r[i] += k * p[i];
      r[i + 1] += p[i];
    }
    return r;
  }
  static std::string list(const std::vector<double>& v) {
    std::ostringstream s;
    s << "[";
    for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
    s << "]";
    return s.str();
  }

  Form form_;
  std::vector<double> values_;
};

}  // namespace mcbf
