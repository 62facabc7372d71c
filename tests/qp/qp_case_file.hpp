// Reader for the text QP case format of tests/qp/cases/README.md (the oracle-check cases).
// Throws std::runtime_error naming the file, the key and the reason on malformed input.
#pragma once

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <plantar/qp/problem.hpp>

namespace plantar::qp::test {

struct QpCase {
  std::string name;
  std::string variant;
  bool expect_feasible = true;
  Matrix H;
  Problem problem;
  std::vector<ConstraintId> warm;
};

namespace detail {

inline double parse_number(const std::string& token, const std::string& where) {
  if (token == "inf" || token == "+inf") return kInf;
  if (token == "-inf") return -kInf;
  std::size_t used = 0;
  const double v = std::stod(token, &used);
  if (used != token.size()) throw std::runtime_error(where + ": bad number '" + token + "'");
  return v;
}

inline ConstraintKind parse_kind(const std::string& text, const std::string& where) {
  const ConstraintKind kinds[] = {ConstraintKind::kEquality, ConstraintKind::kLower,
                                  ConstraintKind::kUpper, ConstraintKind::kBoundLower,
                                  ConstraintKind::kBoundUpper};
  for (ConstraintKind k : kinds) {
    if (text == to_string(k)) return k;
  }
  throw std::runtime_error(where + ": unknown constraint kind '" + text + "'");
}

class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw std::runtime_error(path + ": cannot open");
  }
  // The next line split into words; its first word must be `key`.
  std::vector<std::string> line(const std::string& key) {
    std::string text;
    if (!std::getline(in_, text)) throw std::runtime_error(path_ + ": missing key '" + key + "'");
    std::istringstream words(text);
    std::vector<std::string> out;
    for (std::string w; words >> w;) out.push_back(w);
    if (out.empty() || out[0] != key) {
      throw std::runtime_error(path_ + ": expected key '" + key + "', got '" + text + "'");
    }
    return out;
  }
  Vector vector(const std::string& key, Index expected) {
    const std::vector<std::string> w = line(key);
    if (static_cast<Index>(w.size()) - 1 != expected) {
      throw std::runtime_error(path_ + ": " + key + " has " + std::to_string(w.size() - 1) +
                               " entries, expected " + std::to_string(expected));
    }
    Vector v(expected);
    for (Index i = 0; i < expected; ++i) v[i] = parse_number(w[i + 1], path_ + ": " + key);
    return v;
  }
  Matrix matrix(const std::string& key, Index rows, Index cols) {
    const std::vector<std::string> w = line(key);
    if (w.size() != 3 || std::stol(w[1]) != rows || std::stol(w[2]) != cols) {
      throw std::runtime_error(path_ + ": " + key + " header does not say " +
                               std::to_string(rows) + " " + std::to_string(cols));
    }
    Matrix m(rows, cols);
    for (Index r = 0; r < rows; ++r) {
      for (Index c = 0; c < cols; ++c) {
        std::string token;
        if (!(in_ >> token)) throw std::runtime_error(path_ + ": " + key + " ends early");
        m(r, c) = parse_number(token, path_ + ": " + key);
      }
    }
    if (rows > 0 && cols > 0) {
      std::string rest;
      std::getline(in_, rest);  // the end of the last row
    }
    return m;
  }
  std::string value(const std::string& key) {
    const std::vector<std::string> w = line(key);
    std::string out;
    for (std::size_t i = 1; i < w.size(); ++i) out += (i > 1 ? " " : "") + w[i];
    return out;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
};

}  // namespace detail

inline QpCase read_qp_case(const std::string& path) {
  detail::Reader in(path);
  QpCase c;
  c.name = path.substr(path.find_last_of('/') + 1);
  in.value("qp_holdout");
  in.value("class");
  in.value("id");
  c.variant = in.value("variant");
  c.expect_feasible = in.value("expect") == "feasible";
  const Index n = std::stol(in.value("n"));
  const Index me = std::stol(in.value("me"));
  const Index mi = std::stol(in.value("mi"));
  in.value("bounds");
  c.H = in.matrix("H", n, n);
  Problem& p = c.problem;
  p.g = in.vector("g", n);
  p.A_eq = in.matrix("Aeq", me, n);
  p.b_eq = in.vector("beq", me);
  p.A = in.matrix("A", mi, n);
  p.lower = in.vector("lower", mi);
  p.upper = in.vector("upper", mi);
  const std::vector<std::string> xl = in.line("xlower");
  const Index nb = static_cast<Index>(xl.size()) - 1;
  if (nb != 0 && nb != n) throw std::runtime_error(path + ": xlower needs 0 or n entries");
  p.x_lower.resize(nb);
  for (Index i = 0; i < nb; ++i) p.x_lower[i] = detail::parse_number(xl[i + 1], path + ": xlower");
  p.x_upper = in.vector("xupper", nb);
  const std::vector<std::string> warm = in.line("warm");
  if (warm.size() < 2 || std::stoul(warm[1]) != warm.size() - 2) {
    throw std::runtime_error(path + ": warm count does not match its entries");
  }
  for (std::size_t i = 2; i < warm.size(); ++i) {
    const std::size_t colon = warm[i].find(':');
    if (colon == std::string::npos) throw std::runtime_error(path + ": warm entry without ':'");
    c.warm.push_back({detail::parse_kind(warm[i].substr(0, colon), path + ": warm"),
                      static_cast<std::int32_t>(std::stol(warm[i].substr(colon + 1)))});
  }
  in.line("end");
  return c;
}

}  // namespace plantar::qp::test
