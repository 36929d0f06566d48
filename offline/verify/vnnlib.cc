#include "offline/verify/vnnlib.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

namespace acas::offline::verify {
namespace {

constexpr const char* kSubset =
    "the VNN-LIB subset read here is declare-const X_i/Y_j Real, assert of <=, >=, <, > over "
    "linear terms (+, -, * by a number), and, or; input constraints bound one X_i each";
constexpr std::size_t kMaxTerms = 4096;

struct Node {
  bool list = false;
  std::string atom;
  std::vector<Node> children;
  int line = 0;
};

class Reader {
 public:
  Reader(const std::string& text, std::string source) : text_(text), source_(std::move(source)) {}

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw std::runtime_error(source_ + ":" + std::to_string(line) + ": " + what + "; " + kSubset);
  }

  std::vector<Node> read_all() {
    std::vector<Node> nodes;
    while (skip_space()) {
      nodes.push_back(read_node());
    }
    return nodes;
  }

 private:
  // Skips blanks and ; comments; false at the end of the text.
  bool skip_space() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (c == ';') {
        while (pos_ < text_.size() && text_[pos_] != '\n') {
          ++pos_;
        }
      } else if (std::isspace(static_cast<unsigned char>(c)) != 0) {
        ++pos_;
      } else {
        return true;
      }
    }
    return false;
  }

  Node read_node() {
    Node node;
    node.line = line_;
    if (text_[pos_] == ')') {
      fail(line_, "unbalanced ')'");
    }
    if (text_[pos_] == '(') {
      node.list = true;
      ++pos_;
      for (;;) {
        if (!skip_space()) {
          fail(node.line, "'(' is never closed");
        }
        if (text_[pos_] == ')') {
          ++pos_;
          return node;
        }
        node.children.push_back(read_node());
      }
    }
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '(' && text_[pos_] != ')' && text_[pos_] != ';' &&
           std::isspace(static_cast<unsigned char>(text_[pos_])) == 0) {
      ++pos_;
    }
    node.atom = text_.substr(start, pos_ - start);
    return node;
  }

  const std::string& text_;
  std::string source_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

enum class Kind { kInput, kOutput };

struct Variable {
  Kind kind;
  Eigen::Index index;
};

// sum of coefficient * variable, plus a constant.
struct Linear {
  std::map<Eigen::Index, double> x, y;
  double constant = 0.0;
};

Linear scaled(Linear t, double k) {
  for (auto& [i, a] : t.x) {
    a *= k;
  }
  for (auto& [i, a] : t.y) {
    a *= k;
  }
  t.constant *= k;
  return t;
}

Linear plus(Linear a, const Linear& b) {
  for (const auto& [i, v] : b.x) {
    a.x[i] += v;
  }
  for (const auto& [i, v] : b.y) {
    a.y[i] += v;
  }
  a.constant += b.constant;
  return a;
}

struct PartialBox {
  Eigen::VectorXd lo, hi;
};

class Builder {
 public:
  Builder(const Reader& reader, std::vector<Node> nodes, std::string source, bool region_only)
      : reader_(reader),
        nodes_(std::move(nodes)),
        source_(std::move(source)),
        region_only_(region_only) {}

  Property build() {
    for (const Node& n : nodes_) {
      const std::string head = n.list && !n.children.empty() ? n.children[0].atom : "";
      if (head == "declare-const") {
        declare(n);
      } else if (head != "assert") {
        reader_.fail(n.line, "unsupported command '" + (n.list ? head : n.atom) + "'");
      }
    }
    check_numbering(Kind::kInput, "X");
    if (region_only_) {
      for (const Node& n : nodes_) {
        if (n.children[0].atom == "declare-const" && n.children[1].atom.rfind("Y_", 0) == 0) {
          reader_.fail(n.line,
                       "a region declares no Y_j (the property that reads it fixes the outputs); "
                       "drop the Y_j and their asserts");
        }
      }
    } else {
      check_numbering(Kind::kOutput, "Y");
    }
    Property p;
    p.inputs = inputs_;
    p.outputs = outputs_;
    p.source = source_;
    std::vector<PartialBox> boxes{full_box()};
    std::vector<Conjunction> unsafe{Conjunction{}};
    bool any_output = false;
    int last_line = 1;
    for (const Node& n : nodes_) {
      last_line = n.line;
      if (n.children[0].atom != "assert") {
        continue;
      }
      if (n.children.size() != 2) {
        reader_.fail(n.line, "assert takes one formula");
      }
      const Node& f = n.children[1];
      if (kind_of(f) == Kind::kInput) {
        boxes = cross(boxes, input_formula(f), intersection, f.line, "input boxes");
      } else {
        unsafe = cross(unsafe, output_formula(f), both, f.line,
                       "conjunctions in the unsafe set's disjunctive normal form");
        any_output = true;
      }
    }
    if (!any_output && !region_only_) {
      reader_.fail(last_line, "no assertion over the outputs (the unsafe set would be everything)");
    }
    for (const PartialBox& b : boxes) {
      if ((b.lo.array() > b.hi.array()).any()) {
        continue;
      }
      for (Eigen::Index i = 0; i < inputs_; ++i) {
        if (!std::isfinite(b.lo(i)) || !std::isfinite(b.hi(i))) {
          reader_.fail(last_line, "X_" + std::to_string(i) + " has no " +
                                      (std::isfinite(b.lo(i)) ? "upper" : "lower") +
                                      " bound; bound every input on both sides");
        }
      }
      p.regions.push_back({b.lo, b.hi});
    }
    if (p.regions.empty()) {
      reader_.fail(last_line, "the input region is empty (a lower bound above an upper one)");
    }
    if (!region_only_) {
      p.unsafe = std::move(unsafe);
    }
    return p;
  }

 private:
  void declare(const Node& n) {
    if (n.children.size() != 3 || n.children[1].list || n.children[2].list ||
        n.children[2].atom != "Real") {
      reader_.fail(n.line, "declare-const takes a name and the sort Real");
    }
    const std::string& name = n.children[1].atom;
    const bool input = name.rfind("X_", 0) == 0;
    if (!input && name.rfind("Y_", 0) != 0) {
      reader_.fail(n.line, "'" + name + "': inputs are named X_i and outputs Y_j");
    }
    const std::string digits = name.substr(2);
    if (digits.empty() || digits.size() > 6 ||
        digits.find_first_not_of("0123456789") != std::string::npos) {
      reader_.fail(n.line, "'" + name + "' has no index");
    }
    if (variables_.count(name) != 0) {
      reader_.fail(n.line, "'" + name + "' is declared twice");
    }
    const Eigen::Index index = std::stol(digits);
    variables_[name] = {input ? Kind::kInput : Kind::kOutput, index};
    Eigen::Index& count = input ? inputs_ : outputs_;
    count = std::max(count, index + 1);
  }

  void check_numbering(Kind kind, const char* prefix) {
    const Eigen::Index count = kind == Kind::kInput ? inputs_ : outputs_;
    for (Eigen::Index i = 0; i < count; ++i) {
      if (variables_.count(std::string(prefix) + "_" + std::to_string(i)) == 0) {
        reader_.fail(nodes_.empty() ? 1 : nodes_.front().line,
                     std::string(prefix) + "_" + std::to_string(i) + " is not declared, but " +
                         prefix + "_" + std::to_string(count - 1) + " is");
      }
    }
    if (count == 0) {
      reader_.fail(nodes_.empty() ? 1 : nodes_.back().line,
                   std::string("no ") + prefix + "_i is declared");
    }
  }

  PartialBox full_box() const {
    const double inf = std::numeric_limits<double>::infinity();
    return {Eigen::VectorXd::Constant(inputs_, -inf), Eigen::VectorXd::Constant(inputs_, inf)};
  }

  // Which side of the network a formula speaks of; a formula that speaks of both is refused.
  Kind kind_of(const Node& f) const {
    bool x = false;
    bool y = false;
    collect(f, x, y);
    if (x && y) {
      reader_.fail(f.line, "a formula that mixes inputs and outputs");
    }
    if (!x && !y) {
      reader_.fail(f.line, "a formula without a variable");
    }
    return x ? Kind::kInput : Kind::kOutput;
  }

  void collect(const Node& f, bool& x, bool& y) const {
    if (!f.list) {
      const auto it = variables_.find(f.atom);
      if (it != variables_.end()) {
        (it->second.kind == Kind::kInput ? x : y) = true;
      }
      return;
    }
    for (const Node& c : f.children) {
      collect(c, x, y);
    }
  }

  Linear term(const Node& t) const {
    if (!t.list) {
      const auto it = variables_.find(t.atom);
      Linear l;
      if (it != variables_.end()) {
        (it->second.kind == Kind::kInput ? l.x : l.y)[it->second.index] = 1.0;
        return l;
      }
      char* end = nullptr;
      const double v = std::strtod(t.atom.c_str(), &end);
      if (t.atom.empty() || end != t.atom.c_str() + t.atom.size() || !std::isfinite(v)) {
        reader_.fail(t.line, "'" + t.atom + "' is neither a declared name nor a finite number");
      }
      l.constant = v;
      return l;
    }
    if (t.children.empty() || t.children[0].list) {
      reader_.fail(t.line, "an empty or unnamed term");
    }
    const std::string& op = t.children[0].atom;
    const std::size_t n = t.children.size() - 1;
    if (op == "+" && n >= 1) {
      Linear sum;
      for (std::size_t i = 1; i <= n; ++i) {
        sum = plus(sum, term(t.children[i]));
      }
      return sum;
    }
    if (op == "-" && n == 1) {
      return scaled(term(t.children[1]), -1.0);
    }
    if (op == "-" && n >= 2) {
      Linear difference = term(t.children[1]);
      for (std::size_t i = 2; i <= n; ++i) {
        difference = plus(difference, scaled(term(t.children[i]), -1.0));
      }
      return difference;
    }
    if (op == "*" && n == 2) {
      const Linear a = term(t.children[1]);
      const Linear b = term(t.children[2]);
      const bool a_constant = a.x.empty() && a.y.empty();
      const bool b_constant = b.x.empty() && b.y.empty();
      if (!a_constant && !b_constant) {
        reader_.fail(t.line, "a product of two variables is not linear");
      }
      return a_constant ? scaled(b, a.constant) : scaled(a, b.constant);
    }
    reader_.fail(t.line, "unsupported term '" + op + "' with " + std::to_string(n) + " operands");
  }

  // lhs - rhs, oriented so that the atom reads (lhs - rhs) <= 0 (or < 0).
  Linear atom(const Node& f, bool& strict) const {
    if (!f.list || f.children.size() != 3 || f.children[0].list) {
      reader_.fail(f.line, "expected a comparison (op a b)");
    }
    const std::string& op = f.children[0].atom;
    if (op != "<=" && op != ">=" && op != "<" && op != ">") {
      reader_.fail(f.line, "unsupported operator '" + op + "'");
    }
    strict = op == "<" || op == ">";
    const Linear d = plus(term(f.children[1]), scaled(term(f.children[2]), -1.0));
    return op == "<=" || op == "<" ? d : scaled(d, -1.0);
  }

  bool connective(const Node& f, const char* name) const {
    return f.list && !f.children.empty() && !f.children[0].list && f.children[0].atom == name;
  }

  // Every combination of one part of `a` with one part of `b`: the `and` of two disjunctions.
  template <typename T, typename Combine>
  std::vector<T> cross(const std::vector<T>& a, const std::vector<T>& b, Combine combine, int line,
                       const char* parts) const {
    std::vector<T> out;
    for (const T& p : a) {
      for (const T& q : b) {
        out.push_back(combine(p, q));
        if (out.size() > kMaxTerms) {
          reader_.fail(line, "more than " + std::to_string(kMaxTerms) + " " + parts);
        }
      }
    }
    return out;
  }

  // A formula as a disjunction of parts (input boxes, or conjunctions of output constraints):
  // `or` concatenates its operands' parts, `and` crosses them, starting from `unit`.
  template <typename T, typename Leaf, typename Combine>
  std::vector<T> normal_form(const Node& f, const T& unit, Leaf leaf, Combine combine,
                             const char* parts) const {
    if (!connective(f, "and") && !connective(f, "or")) {
      return leaf(f);
    }
    const bool conjunction = connective(f, "and");
    std::vector<T> out;
    if (conjunction) {
      out.push_back(unit);
    }
    for (std::size_t i = 1; i < f.children.size(); ++i) {
      std::vector<T> part = normal_form(f.children[i], unit, leaf, combine, parts);
      if (conjunction) {
        out = cross(out, part, combine, f.line, parts);
      } else {
        out.insert(out.end(), part.begin(), part.end());
      }
    }
    return out;
  }

  static PartialBox intersection(const PartialBox& p, const PartialBox& q) {
    return {p.lo.cwiseMax(q.lo), p.hi.cwiseMin(q.hi)};
  }

  static Conjunction both(const Conjunction& p, const Conjunction& q) {
    Conjunction c = p;
    c.insert(c.end(), q.begin(), q.end());
    return c;
  }

  std::vector<PartialBox> input_formula(const Node& f) const {
    return normal_form(
        f, full_box(), [this](const Node& a) { return input_bound(a); }, intersection,
        "input boxes");
  }

  std::vector<Conjunction> output_formula(const Node& f) const {
    return normal_form(
        f, Conjunction{}, [this](const Node& a) { return output_constraint(a); }, both,
        "conjunctions in the unsafe set's disjunctive normal form");
  }

  std::vector<PartialBox> input_bound(const Node& f) const {
    bool strict = false;
    const Linear l = atom(f, strict);
    if (strict) {
      reader_.fail(f.line, "a strict bound of an input; bound inputs with <= or >=");
    }
    std::vector<std::pair<Eigen::Index, double>> nonzero;
    for (const auto& [i, a] : l.x) {
      if (a != 0.0) {
        nonzero.emplace_back(i, a);
      }
    }
    if (nonzero.size() != 1) {
      reader_.fail(f.line, "an input constraint that is not a bound of one X_i");
    }
    const auto [i, a] = nonzero.front();
    PartialBox box = full_box();
    (a > 0 ? box.hi : box.lo)(i) = -l.constant / a;
    return {box};
  }

  std::vector<Conjunction> output_constraint(const Node& f) const {
    LinearConstraint c;
    const Linear l = atom(f, c.strict);
    c.coefficients = Eigen::VectorXd::Zero(outputs_);
    for (const auto& [j, a] : l.y) {
      c.coefficients(j) = a;
    }
    c.bound = -l.constant;
    return {{c}};
  }

  const Reader& reader_;
  std::vector<Node> nodes_;
  std::string source_;
  std::map<std::string, Variable> variables_;
  Eigen::Index inputs_ = 0;
  Eigen::Index outputs_ = 0;
  bool region_only_ = false;
};

}  // namespace

Property parse_vnnlib(const std::string& text, const std::string& source, bool region_only) {
  Reader reader(text, source);
  std::vector<Node> nodes = reader.read_all();
  for (const Node& n : nodes) {
    if (!n.list || n.children.empty() || n.children[0].list) {
      reader.fail(n.line, "expected a command in parentheses");
    }
  }
  return Builder(reader, std::move(nodes), source, region_only).build();
}

Property read_vnnlib(const std::filesystem::path& path, bool region_only) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error(path.string() + ": cannot open the property file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_vnnlib(text.str(), path.string(), region_only);
}

}  // namespace acas::offline::verify
