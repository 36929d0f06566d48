#include "tests/support/dbc.h"

#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace acas::test {

namespace {

constexpr std::uint32_t kExtendedFlag = 0x8000'0000U;

struct Token {
  enum class Kind : std::uint8_t { kWord, kNumber, kString, kPunct, kEnd };
  Kind kind = Kind::kEnd;
  std::string text;
  int line = 0;
};

bool is_word_start(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) != 0 || c == '_';
}
bool is_word_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
}
bool is_digit(char c) {
  return std::isdigit(static_cast<unsigned char>(c)) != 0;
}

[[noreturn]] void fail(int line, const std::string& what) {
  throw std::runtime_error("dbc line " + std::to_string(line) + ": " + what);
}

// Words, numbers (a sign directly before a digit belongs to the number), strings and the
// punctuation : | @ ( ) [ ] , ; + -.
std::vector<Token> tokenize(std::string_view text) {
  std::vector<Token> tokens;
  int line = 1;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c)) != 0) {
      ++i;
      continue;
    }
    Token token;
    token.line = line;
    const std::size_t begin = i;
    if (c == '"') {
      token.kind = Token::Kind::kString;
      ++i;
      while (i < text.size() && text[i] != '"') {
        line += text[i] == '\n' ? 1 : 0;
        ++i;
      }
      if (i == text.size()) {
        fail(token.line, "unterminated string");
      }
      token.text = std::string(text.substr(begin + 1, i - begin - 1));
      ++i;
    } else if (is_word_start(c)) {
      token.kind = Token::Kind::kWord;
      while (i < text.size() && is_word_char(text[i])) {
        ++i;
      }
      token.text = std::string(text.substr(begin, i - begin));
    } else if (is_digit(c) || ((c == '-' || c == '+' || c == '.') && i + 1 < text.size() &&
                               is_digit(text[i + 1]))) {
      token.kind = Token::Kind::kNumber;
      ++i;
      while (i < text.size()) {
        const char d = text[i];
        const bool exponent_sign =
            (d == '-' || d == '+') && (text[i - 1] == 'e' || text[i - 1] == 'E');
        if (!is_digit(d) && d != '.' && d != 'e' && d != 'E' && !exponent_sign) {
          break;
        }
        ++i;
      }
      token.text = std::string(text.substr(begin, i - begin));
    } else if (std::string_view(":|@()[],;+-").find(c) != std::string_view::npos) {
      token.kind = Token::Kind::kPunct;
      token.text = std::string(1, c);
      ++i;
    } else {
      fail(line, std::string("unexpected character '") + c + "'");
    }
    tokens.push_back(std::move(token));
  }
  Token end;
  end.line = line;
  tokens.push_back(end);
  return tokens;
}

class Parser {
 public:
  explicit Parser(std::vector<Token> tokens) : tokens_(std::move(tokens)) {}

  Dbc parse() {
    while (peek().kind != Token::Kind::kEnd) {
      statement();
    }
    return std::move(dbc_);
  }

 private:
  const Token& peek() const { return tokens_[pos_]; }
  const Token& take() {
    const Token& token = tokens_[pos_];
    if (token.kind != Token::Kind::kEnd) {
      ++pos_;
    }
    return token;
  }
  bool at(std::string_view text) const {
    return peek().kind != Token::Kind::kString && peek().text == text;
  }
  void expect(std::string_view text) {
    if (!at(text)) {
      fail(peek().line, "expected '" + std::string(text) + "', found '" + peek().text + "'");
    }
    take();
  }
  std::string word() {
    if (peek().kind != Token::Kind::kWord) {
      fail(peek().line, "expected a name, found '" + peek().text + "'");
    }
    return take().text;
  }
  std::string string() {
    if (peek().kind != Token::Kind::kString) {
      fail(peek().line, "expected a string");
    }
    return take().text;
  }
  double number() {
    if (peek().kind != Token::Kind::kNumber) {
      fail(peek().line, "expected a number, found '" + peek().text + "'");
    }
    const Token& token = take();
    std::size_t used = 0;
    const double value = std::stod(token.text, &used);
    if (used != token.text.size()) {
      fail(token.line, "bad number '" + token.text + "'");
    }
    return value;
  }
  std::int64_t integer() {
    const int line = peek().line;
    const std::string text = peek().text;
    const double value = number();
    if (value != std::floor(value) || std::fabs(value) > 9.0e15) {
      fail(line, "expected an integer, found '" + text + "'");
    }
    return static_cast<std::int64_t>(value);
  }
  // Skips to the end of a ';'-terminated statement.
  void skip_statement() {
    while (!at(";")) {
      if (peek().kind == Token::Kind::kEnd) {
        fail(peek().line, "missing ';'");
      }
      take();
    }
    take();
  }

  void statement() {
    const Token& head = peek();
    if (head.kind != Token::Kind::kWord) {
      fail(head.line, "expected a keyword, found '" + head.text + "'");
    }
    const std::string keyword = take().text;
    if (keyword == "VERSION") {
      dbc_.version = string();
    } else if (keyword == "NS_") {
      expect(":");
      while (peek().kind == Token::Kind::kWord && !at("BS_")) {
        take();
      }
    } else if (keyword == "BS_") {
      expect(":");
      skip_line(head.line);
    } else if (keyword == "BU_") {
      expect(":");
      while (peek().kind == Token::Kind::kWord && peek().line == head.line) {
        dbc_.nodes.push_back(take().text);
      }
    } else if (keyword == "BO_") {
      message();
    } else if (keyword == "SG_") {
      signal(head.line);
    } else if (keyword == "CM_") {
      comment();
    } else if (keyword == "VAL_") {
      value_table();
    } else if (keyword == "BA_DEF_" || keyword == "BA_DEF_DEF_" || keyword == "BA_") {
      skip_statement();
    } else {
      fail(head.line, "unsupported statement '" + keyword + "'");
    }
  }

  void skip_line(int line) {
    while (peek().kind != Token::Kind::kEnd && peek().line == line) {
      take();
    }
  }

  void message() {
    DbcMessage msg;
    const int line = peek().line;
    const std::int64_t raw_id = integer();
    if (raw_id < 0 || raw_id > std::numeric_limits<std::uint32_t>::max()) {
      fail(line, "identifier out of range");
    }
    const auto id = static_cast<std::uint32_t>(raw_id);
    msg.extended = (id & kExtendedFlag) != 0;
    msg.id = id & ~kExtendedFlag;
    msg.name = word();
    expect(":");
    const std::int64_t dlc = integer();
    if (dlc < 0 || dlc > 8) {
      fail(line, "DLC of a classic CAN frame is 0..8");
    }
    msg.dlc = static_cast<unsigned>(dlc);
    msg.sender = word();
    if (find_message_by_id(id) != nullptr) {
      fail(line, "duplicate message identifier");
    }
    dbc_.messages.push_back(std::move(msg));
  }

  void signal(int line) {
    if (dbc_.messages.empty()) {
      fail(line, "SG_ before any BO_");
    }
    DbcSignal sig;
    sig.name = word();
    if (!at(":")) {
      const std::string mux = word();
      if (mux == "M") {
        sig.mux = DbcSignal::Mux::kMultiplexor;
      } else if (mux.size() > 1 && mux[0] == 'm' &&
                 mux.find_first_not_of("0123456789", 1) == std::string::npos) {
        sig.mux = DbcSignal::Mux::kMultiplexed;
        sig.mux_value = static_cast<std::uint32_t>(std::stoul(mux.substr(1)));
      } else {
        fail(line, "bad multiplexer indicator '" + mux + "'");
      }
    }
    expect(":");
    sig.start = static_cast<unsigned>(integer());
    expect("|");
    sig.length = static_cast<unsigned>(integer());
    expect("@");
    const std::int64_t order = integer();
    if (order != 0 && order != 1) {
      fail(line, "byte order must be 0 or 1");
    }
    sig.little_endian = order == 1;
    if (at("+") || at("-")) {
      sig.is_signed = take().text == "-";
    } else {
      fail(line, "expected '+' or '-' after the byte order");
    }
    expect("(");
    sig.factor = number();
    expect(",");
    sig.offset = number();
    expect(")");
    expect("[");
    sig.min = number();
    expect("|");
    sig.max = number();
    expect("]");
    sig.unit = string();
    while (peek().kind == Token::Kind::kWord && peek().line == line) {
      sig.receivers.push_back(take().text);
      if (at(",") && peek().line == line) {
        take();
      }
    }
    if (!sig.little_endian) {
      fail(line, "big-endian (Motorola) signals are not supported");
    }
    if (sig.length == 0 || sig.length > 64 || sig.start + sig.length > 64) {
      fail(line, "signal bits outside a 64-bit payload");
    }
    if (!(sig.factor > 0.0)) {
      fail(line, "factor must be positive");
    }
    if (sig.min > sig.max) {
      fail(line, "min above max");
    }
    DbcMessage& msg = dbc_.messages.back();
    if (msg.find(sig.name) != nullptr) {
      fail(line, "duplicate signal '" + sig.name + "'");
    }
    msg.signals.push_back(std::move(sig));
  }

  void comment() {
    const int line = peek().line;
    if (peek().kind == Token::Kind::kString) {
      dbc_.comment = string();
    } else {
      const std::string scope = word();
      if (scope == "BU_") {
        const std::string node = word();
        std::string text = string();
        dbc_.node_comments[node] = std::move(text);
      } else if (scope == "BO_") {
        DbcMessage& msg = message_by_id(line);
        msg.comment = string();
      } else if (scope == "SG_") {
        DbcMessage& msg = message_by_id(line);
        DbcSignal& sig = signal_of(msg, line);
        sig.comment = string();
      } else {
        fail(line, "unsupported comment scope '" + scope + "'");
      }
    }
    expect(";");
  }

  void value_table() {
    const int line = peek().line;
    DbcMessage& msg = message_by_id(line);
    DbcSignal& sig = signal_of(msg, line);
    while (!at(";")) {
      const std::int64_t value = integer();
      std::string name = string();
      sig.values[value] = std::move(name);
    }
    take();
  }

  DbcMessage* find_message_by_id(std::uint32_t raw_id) {
    for (DbcMessage& msg : dbc_.messages) {
      if ((msg.id | (msg.extended ? kExtendedFlag : 0U)) == raw_id) {
        return &msg;
      }
    }
    return nullptr;
  }
  DbcMessage& message_by_id(int line) {
    const std::int64_t raw_id = integer();
    DbcMessage* msg = find_message_by_id(static_cast<std::uint32_t>(raw_id));
    if (msg == nullptr) {
      fail(line, "no message with identifier " + std::to_string(raw_id));
    }
    return *msg;
  }
  DbcSignal& signal_of(DbcMessage& msg, int line) {
    const std::string name = word();
    for (DbcSignal& sig : msg.signals) {
      if (sig.name == name) {
        return sig;
      }
    }
    fail(line, "no signal " + name + " in " + msg.name);
  }

  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  Dbc dbc_;
};

std::int64_t raw_bound(double physical, double offset, double factor, bool lower) {
  const double x = (physical - offset) / factor;
  const double nearest = std::round(x);
  if (std::fabs(x - nearest) < 1e-6) {
    return static_cast<std::int64_t>(nearest);
  }
  return static_cast<std::int64_t>(lower ? std::ceil(x) : std::floor(x));
}

void check_bits(const DbcSignal& sig, std::size_t bytes) {
  if ((sig.start + sig.length + 7) / 8 > bytes) {
    throw std::runtime_error("signal " + sig.name + " lies beyond the frame's data");
  }
}

}  // namespace

std::int64_t DbcSignal::raw_min() const {
  return raw_bound(min, offset, factor, true);
}
std::int64_t DbcSignal::raw_max() const {
  return raw_bound(max, offset, factor, false);
}
std::int64_t DbcSignal::bits_min() const {
  return is_signed ? -(std::int64_t{1} << (length - 1)) : 0;
}
std::int64_t DbcSignal::bits_max() const {
  const unsigned value_bits = is_signed ? length - 1 : length;
  return value_bits >= 63 ? std::numeric_limits<std::int64_t>::max()
                          : (std::int64_t{1} << value_bits) - 1;
}

std::int64_t DbcSignal::read(std::span<const std::uint8_t> data) const {
  check_bits(*this, data.size());
  std::uint64_t raw = 0;
  for (unsigned i = 0; i < length; ++i) {
    const unsigned bit = start + i;
    raw |= static_cast<std::uint64_t>((data[bit / 8] >> (bit % 8)) & 1U) << i;
  }
  if (is_signed && length < 64 && ((raw >> (length - 1)) & 1U) != 0) {
    raw |= ~std::uint64_t{0} << length;
  }
  return static_cast<std::int64_t>(raw);
}

void DbcSignal::write(std::span<std::uint8_t> data, std::int64_t raw) const {
  check_bits(*this, data.size());
  const auto bits = static_cast<std::uint64_t>(raw);
  for (unsigned i = 0; i < length; ++i) {
    const unsigned bit = start + i;
    const auto mask = static_cast<std::uint8_t>(1U << (bit % 8));
    if (((bits >> i) & 1U) != 0) {
      data[bit / 8] = static_cast<std::uint8_t>(data[bit / 8] | mask);
    } else {
      data[bit / 8] = static_cast<std::uint8_t>(data[bit / 8] & ~mask);
    }
  }
}

const DbcSignal* DbcMessage::find(std::string_view signal) const {
  for (const DbcSignal& sig : signals) {
    if (sig.name == signal) {
      return &sig;
    }
  }
  return nullptr;
}

const DbcSignal* DbcMessage::multiplexor() const {
  for (const DbcSignal& sig : signals) {
    if (sig.mux == DbcSignal::Mux::kMultiplexor) {
      return &sig;
    }
  }
  return nullptr;
}

std::vector<const DbcSignal*> DbcMessage::active(std::optional<std::uint32_t> mux_value) const {
  std::vector<const DbcSignal*> out;
  for (const DbcSignal& sig : signals) {
    if (sig.mux != DbcSignal::Mux::kMultiplexed || !mux_value || sig.mux_value == *mux_value) {
      out.push_back(&sig);
    }
  }
  return out;
}

const DbcMessage* Dbc::find(std::string_view message) const {
  for (const DbcMessage& msg : messages) {
    if (msg.name == message) {
      return &msg;
    }
  }
  return nullptr;
}

Dbc parse_dbc(std::string_view text) {
  return Parser(tokenize(text)).parse();
}

Dbc load_dbc(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error(path + ": cannot open the DBC file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return parse_dbc(text.str());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace acas::test
