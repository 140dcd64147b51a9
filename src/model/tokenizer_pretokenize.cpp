// Pre-tokenization for byte-level BPE, step by step as Hugging Face tokenizers applies a Sequence: every
// step splits each piece the previous steps produced. Regexes run on ICU with Oniguruma's (Hugging Face's
// engine) line semantics: `$` matches before a "\n" as well as at the end, and `\s` also covers U+000B and
// U+0085, which ICU's `\s` leaves out.

#include "model/tokenizer_bpe.hpp"

#include <navee/core/error.hpp>

#include <unicode/regex.h>
#include <unicode/uchar.h>
#include <unicode/unistr.h>

#include <algorithm>
#include <array>

namespace navee::tokenizer_detail {
namespace {

// ---- GPT-2 byte alphabet ----

struct ByteAlphabet {
  std::array<std::string, 256> utf8;
  std::array<int, 512> byte_of{};  // code point -> byte (only code points below 512 occur)
  ByteAlphabet() {
    byte_of.fill(-1);
    int next = 256;
    for (int b = 0; b < 256; ++b) {
      const bool printable = (b >= '!' && b <= '~') || (b >= 0xA1 && b <= 0xAC) || (b >= 0xAE && b <= 0xFF);
      const int cp = printable ? b : next++;
      byte_of[static_cast<size_t>(cp)] = b;
      std::string& s = utf8[static_cast<size_t>(b)];
      if (cp < 0x80) {
        s = std::string(1, static_cast<char>(cp));
      } else {
        s += static_cast<char>(0xC0 | (cp >> 6));
        s += static_cast<char>(0x80 | (cp & 0x3F));
      }
    }
  }
};

const ByteAlphabet& alphabet() {
  static const ByteAlphabet a;
  return a;
}

// ---- UTF-8 <-> UTF-16 with offsets ----

// Decodes one UTF-8 sequence at s[i]; an invalid or truncated one counts as the single byte s[i] and
// decodes to U+FFFD (so that odd input still reaches the byte-level stage byte for byte).
uint32_t decode_utf8(std::string_view s, size_t i, size_t& len) {
  const auto c = static_cast<unsigned char>(s[i]);
  len = 1;
  if (c < 0x80) return c;
  int n = 0;
  uint32_t cp = 0;
  if ((c & 0xE0) == 0xC0) {
    n = 1;
    cp = c & 0x1F;
  } else if ((c & 0xF0) == 0xE0) {
    n = 2;
    cp = c & 0x0F;
  } else if ((c & 0xF8) == 0xF0) {
    n = 3;
    cp = c & 0x07;
  } else {
    return 0xFFFD;
  }
  if (i + static_cast<size_t>(n) >= s.size()) return 0xFFFD;  // truncated
  for (int k = 1; k <= n; ++k) {
    const auto cc = static_cast<unsigned char>(s[i + static_cast<size_t>(k)]);
    if ((cc & 0xC0) != 0x80) return 0xFFFD;
    cp = (cp << 6) | (cc & 0x3F);
  }
  static constexpr uint32_t kMin[] = {0, 0x80, 0x800, 0x10000};
  if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0xFFFD;
  len = static_cast<size_t>(n) + 1;
  return cp;
}

// The text as UTF-16 plus, for every UTF-16 index (and the end), its byte offset in the UTF-8 text.
struct Utf16 {
  icu::UnicodeString text;
  std::vector<size_t> byte_at;
};

Utf16 to_utf16(std::string_view s) {
  Utf16 u;
  u.byte_at.reserve(s.size() + 1);
  for (size_t i = 0; i < s.size();) {
    size_t len = 0;
    const uint32_t cp = decode_utf8(s, i, len);
    u.text.append(static_cast<UChar32>(cp));
    u.byte_at.push_back(i);
    if (cp >= 0x10000) u.byte_at.push_back(i);  // the low surrogate
    i += len;
  }
  u.byte_at.push_back(s.size());
  return u;
}

// Oniguruma's \s (and \S) in ICU terms.
std::string onig_whitespace(std::string_view regex) {
  std::string out;
  bool in_class = false;
  for (size_t i = 0; i < regex.size(); ++i) {
    const char c = regex[i];
    if (c == '\\' && i + 1 < regex.size()) {
      const char n = regex[i + 1];
      if (n == 's') out += in_class ? "\\s\\x{0B}\\x{85}" : "[\\s\\x{0B}\\x{85}]";
      else if (n == 'S' && !in_class) out += "[^\\s\\x{0B}\\x{85}]";
      else out += regex.substr(i, 2);
      ++i;
      continue;
    }
    if (c == '[' && !in_class) in_class = true;
    else if (c == ']' && in_class) in_class = false;
    out += c;
  }
  return out;
}

}  // namespace

const std::string& byte_to_unicode(uint8_t b) { return alphabet().utf8[b]; }

int unicode_to_byte(uint32_t code_point) {
  return code_point < 512 ? alphabet().byte_of[code_point] : -1;
}

void append_byte_level_decoded(std::string_view piece, std::string& out) {
  for (size_t i = 0; i < piece.size();) {
    size_t len = 0;
    const uint32_t cp = decode_utf8(piece, i, len);
    const int b = unicode_to_byte(cp);
    if (b >= 0) out += static_cast<char>(b);
    else out.append(piece.substr(i, len));
    i += len;
  }
}

struct PreTokenizer::Step {
  enum class Kind { Split, Digits, ByteLevel } kind = Kind::Split;
  enum class Behavior { Isolated, Removed, MergedWithPrevious, MergedWithNext, Contiguous } behavior = Behavior::Isolated;
  bool invert = false;
  std::unique_ptr<icu::RegexPattern> regex;  // Split; ByteLevel with use_regex (GPT-2's)
  bool individual_digits = false;
  bool add_prefix_space = false;

  // Segments of a piece: [begin, end) byte ranges, and whether each is a match (delimiter).
  struct Segment {
    size_t begin, end;
    bool match;
  };

  std::vector<Segment> segments(std::string_view piece) const {
    std::vector<Segment> segs;
    size_t at = 0;
    const auto add_match = [&](size_t b, size_t e) {
      if (b > at) segs.push_back({at, b, false});
      if (e > b) segs.push_back({b, e, true});
      at = e;
    };
    if (kind == Kind::Digits) {
      for (size_t i = 0; i < piece.size();) {
        size_t len = 0;
        const uint32_t cp = decode_utf8(piece, i, len);
        const auto type = u_charType(static_cast<UChar32>(cp));
        // Rust's char::is_numeric, which Hugging Face's Digits uses: Nd, Nl and No.
        if (type == U_DECIMAL_DIGIT_NUMBER || type == U_LETTER_NUMBER || type == U_OTHER_NUMBER) add_match(i, i + len);
        i += len;
      }
    } else {
      const Utf16 u = to_utf16(piece);
      UErrorCode status = U_ZERO_ERROR;
      std::unique_ptr<icu::RegexMatcher> m(regex->matcher(u.text, status));
      if (U_FAILURE(status)) fail("pre-tokenizer: ICU cannot match: {}", u_errorName(status));
      while (m->find(status) && U_SUCCESS(status)) {
        const auto b = static_cast<size_t>(m->start(status));
        const auto e = static_cast<size_t>(m->end(status));
        if (e > b) add_match(u.byte_at[b], u.byte_at[e]);
      }
      if (U_FAILURE(status)) fail("pre-tokenizer: ICU matching failed: {}", u_errorName(status));
    }
    if (at < piece.size()) segs.push_back({at, piece.size(), false});
    if (invert) {
      for (auto& s : segs) s.match = !s.match;
    }
    return segs;
  }

  // Hugging Face's SplitDelimiterBehavior over the segments.
  void split(std::string_view piece, std::vector<std::string>& out) const {
    std::vector<Segment> segs = segments(piece);
    std::vector<Segment> merged;
    const Behavior b = kind == Kind::Digits ? (individual_digits ? Behavior::Isolated : Behavior::Contiguous) : behavior;
    switch (b) {
      case Behavior::Isolated: merged = segs; break;
      case Behavior::Removed:
        for (const auto& s : segs)
          if (!s.match) merged.push_back(s);
        break;
      case Behavior::MergedWithPrevious: {
        bool previous_match = false;
        for (const auto& s : segs) {
          if (s.match && !previous_match && !merged.empty()) merged.back().end = s.end;
          else merged.push_back(s);
          previous_match = s.match;
        }
        break;
      }
      case Behavior::MergedWithNext: {
        bool previous_match = false;
        for (auto it = segs.rbegin(); it != segs.rend(); ++it) {
          if (it->match && !previous_match && !merged.empty()) merged.back().begin = it->begin;
          else merged.push_back(*it);
          previous_match = it->match;
        }
        std::reverse(merged.begin(), merged.end());
        break;
      }
      case Behavior::Contiguous: {
        bool previous_match = false;
        for (const auto& s : segs) {
          if (s.match && previous_match && !merged.empty()) merged.back().end = s.end;
          else merged.push_back(s);
          previous_match = s.match;
        }
        break;
      }
    }
    for (const auto& s : merged)
      if (s.end > s.begin) out.emplace_back(piece.substr(s.begin, s.end - s.begin));
  }

  void apply(std::vector<std::string>& pieces) const {
    std::vector<std::string> out;
    out.reserve(pieces.size() * 2);
    for (std::string& p : pieces) {
      if (kind != Kind::ByteLevel) {
        split(p, out);
        continue;
      }
      if (add_prefix_space && (p.empty() || p[0] != ' ')) p.insert(p.begin(), ' ');
      std::vector<std::string> parts;
      if (regex) split(p, parts);
      else parts.push_back(std::move(p));
      for (const std::string& part : parts) {
        std::string mapped;
        mapped.reserve(part.size() * 2);
        for (const char c : part) mapped += byte_to_unicode(static_cast<uint8_t>(c));
        out.push_back(std::move(mapped));
      }
    }
    pieces = std::move(out);
  }
};

PreTokenizer::PreTokenizer() = default;
PreTokenizer::~PreTokenizer() = default;

namespace {

// GPT-2's pre-tokenizer regex (ByteLevel with use_regex).
constexpr std::string_view kGpt2Regex =
    "'s|'t|'re|'ve|'m|'ll|'d| ?\\p{L}+| ?\\p{N}+| ?[^\\s\\p{L}\\p{N}]+|\\s+(?!\\S)|\\s+";

std::unique_ptr<icu::RegexPattern> compile(std::string_view regex, const std::string& where) {
  const std::string icu_form = onig_whitespace(regex);
  UParseError pe{};
  UErrorCode status = U_ZERO_ERROR;
  std::unique_ptr<icu::RegexPattern> p(icu::RegexPattern::compile(
      icu::UnicodeString::fromUTF8(icu::StringPiece(icu_form.data(), static_cast<int32_t>(icu_form.size()))),
      UREGEX_MULTILINE | UREGEX_UNIX_LINES, pe, status));
  if (U_FAILURE(status) || !p)
    fail("{}: pre-tokenizer regex '{}' does not compile ({} at offset {})", where, regex, u_errorName(status), pe.offset);
  return p;
}

bool parse_flag(std::string_view s, const std::string& where, std::string_view step) {
  if (s == "0") return false;
  if (s == "1") return true;
  fail("{}: pre-tokenizer step '{}': expected 0 or 1, got '{}'", where, step, s);
}

}  // namespace

std::shared_ptr<const PreTokenizer> PreTokenizer::from_steps(const std::vector<std::string>& steps, const std::string& where) {
  auto pt = std::make_shared<PreTokenizer>();
  for (const std::string& text : steps) {
    const std::string_view s = text;
    auto step = std::make_unique<Step>();
    const auto word = [&](size_t& pos) {
      const size_t sp = s.find(' ', pos);
      const std::string_view w = s.substr(pos, sp == std::string_view::npos ? std::string_view::npos : sp - pos);
      pos = sp == std::string_view::npos ? s.size() : sp + 1;
      return w;
    };
    size_t pos = 0;
    const std::string_view kind = word(pos);
    if (kind == "split") {
      step->kind = Step::Kind::Split;
      const std::string_view behavior = word(pos);
      if (behavior == "isolated") step->behavior = Step::Behavior::Isolated;
      else if (behavior == "removed") step->behavior = Step::Behavior::Removed;
      else if (behavior == "merged_with_previous") step->behavior = Step::Behavior::MergedWithPrevious;
      else if (behavior == "merged_with_next") step->behavior = Step::Behavior::MergedWithNext;
      else if (behavior == "contiguous") step->behavior = Step::Behavior::Contiguous;
      else fail("{}: pre-tokenizer step '{}': unknown split behavior '{}'", where, s, behavior);
      step->invert = parse_flag(word(pos), where, s);
      if (pos >= s.size()) fail("{}: pre-tokenizer step '{}' has no regex", where, s);
      step->regex = compile(s.substr(pos), where);
    } else if (kind == "digits") {
      step->kind = Step::Kind::Digits;
      step->individual_digits = parse_flag(word(pos), where, s);
    } else if (kind == "byte_level") {
      step->kind = Step::Kind::ByteLevel;
      step->add_prefix_space = parse_flag(word(pos), where, s);
      if (parse_flag(word(pos), where, s)) step->regex = compile(kGpt2Regex, where);
    } else {
      fail("{}: pre-tokenizer step '{}': expected split, digits or byte_level", where, s);
    }
    if (kind != "split" && pos < s.size()) fail("{}: pre-tokenizer step '{}' has extra words", where, s);
    pt->steps_.push_back(std::move(step));
  }
  return pt;
}

std::shared_ptr<const PreTokenizer> PreTokenizer::from_llama_name(std::string_view pre, const std::string& where) {
  // llama.cpp's regex lists (src/llama-vocab.cpp), each applied as an isolating split, then the bytes
  // mapped without GPT-2's regex. Non-ASCII characters are written as \x{...} escapes: some of them are
  // not NFC-stable and an editor that normalises would silently change the class.
  const auto splits = [&](std::initializer_list<std::string_view> regexes) {
    std::vector<std::string> steps;
    for (const auto r : regexes) steps.push_back("split isolated 0 " + std::string(r));
    steps.emplace_back("byte_level 0 0");
    return from_steps(steps, where);
  };
  if (pre == "deepseek-llm") {
    return splits({
        "[\\r\\n]",
        "\\s?[A-Za-z\\x{B5}\\x{C0}-\\x{D6}\\x{D8}-\\x{F6}\\x{F8}-\\x{1BA}\\x{1BC}-\\x{1BF}\\x{1C4}-\\x{293}\\x{295}-"
        "\\x{2AF}\\x{370}-\\x{373}\\x{376}\\x{377}\\x{37B}-\\x{37D}\\x{37F}\\x{386}\\x{388}-\\x{38A}\\x{38C}\\x{38E}-"
        "\\x{3A1}\\x{3A3}-\\x{3F5}\\x{3F7}-\\x{481}\\x{48A}-\\x{52F}\\x{531}-\\x{556}\\x{10A0}-\\x{10C5}\\x{13A0}-"
        "\\x{13F5}\\x{13F8}-\\x{13FD}\\x{1C90}-\\x{1CBA}\\x{1CBD}-\\x{1CBF}\\x{1D00}-\\x{1D2B}\\x{1D6B}-\\x{1D77}"
        "\\x{1D79}-\\x{1D9A}\\x{1E00}-\\x{1F15}\\x{1F18}-\\x{1F1D}\\x{1F20}-\\x{1F45}\\x{1F48}-\\x{1F4D}\\x{1F50}-"
        "\\x{1F57}\\x{1F59}\\x{1F5B}\\x{1F5D}\\x{1F5F}-\\x{1F7D}\\x{1F80}-\\x{1FB4}\\x{1FB6}-\\x{1FBC}\\x{1FBE}"
        "\\x{1FC2}-\\x{1FC4}\\x{1FC6}-\\x{1FCC}\\x{1FD0}-\\x{1FD3}\\x{1FD6}-\\x{1FDB}\\x{1FE0}-\\x{1FEC}\\x{1FF2}-"
        "\\x{1FF4}\\x{1FF6}-\\x{1FFC}\\x{2102}\\x{2107}\\x{210A}-\\x{2113}\\x{2115}\\x{2119}-\\x{211D}\\x{2124}"
        "\\x{2126}\\x{2128}\\x{212A}-\\x{212D}\\x{212F}-\\x{2134}\\x{2139}\\x{213C}-\\x{213F}\\x{2145}-\\x{2149}"
        "\\x{214E}\\x{2183}\\x{2184}\\x{2C00}-\\x{2C7B}\\x{2C7E}-\\x{2CE4}\\x{2CEB}-\\x{2CEE}\\x{2CF2}\\x{2CF3}"
        "\\x{A640}-\\x{A66D}\\x{A680}-\\x{A69B}\\x{A722}-\\x{A76F}\\x{A771}-\\x{A787}\\x{A78B}-\\x{A78E}\\x{AB70}-"
        "\\x{ABBF}\\x{FB00}-\\x{FB06}\\x{FB13}-\\x{FB17}\\x{FF21}-\\x{FF3A}\\x{FF41}-\\x{FF5A}\\x{10400}-\\x{1044F}"
        "\\x{104B0}-\\x{104D3}\\x{104D8}-\\x{104FB}\\x{10C80}-\\x{10CB2}\\x{10CC0}-\\x{10CF2}\\x{118A0}-\\x{118DF}"
        "\\x{1E900}-\\x{1E943}]+",
        "\\s?[!-/:-~\\x{FF01}-\\x{FF0F}\\x{FF1A}-\\x{FF5E}\\x{2018}-\\x{201F}\\x{3000}-\\x{3002}]+",
        "\\s+$",
        "[\\x{4E00}-\\x{9FA5}\\x{800}-\\x{4E00}\\x{AC00}-\\x{D7FF}]+",
        "\\p{N}+",
    });
  }
  if (pre == "deepseek-v3") {
    return splits({
        "\\p{N}{1,3}",
        "[\\x{4E00}-\\x{9FA5}\\x{3040}-\\x{309F}\\x{30A0}-\\x{30FF}]+",
        "[!\"#$%&'()*+,\\-./:;<=>?@\\[\\\\\\]^_`{|}~][A-Za-z]+|[^\\r\\n\\p{L}\\p{P}\\p{S}]?[\\p{L}\\p{M}]+| "
        "?[\\p{P}\\p{S}]+[\\r\\n]*|\\s*[\\r\\n]+|\\s+(?!\\S)|\\s+",
    });
  }
  if (pre == "llama-bpe" || pre == "llama3") {
    return splits({
        "(?i:'s|'t|'re|'ve|'m|'ll|'d)|[^\\r\\n\\p{L}\\p{N}]?\\p{L}+|\\p{N}{1,3}| ?[^\\s\\p{L}\\p{N}]+[\\r\\n]*|\\s*[\\r\\n]+|"
        "\\s+(?!\\S)|\\s+",
    });
  }
  if (pre == "gpt-2" || pre == "gpt2" || pre == "default") return from_steps({"byte_level 0 1"}, where);
  fail("{}: tokenizer.ggml.pre '{}' is not one navee knows (deepseek-llm, deepseek-v3, llama-bpe, gpt-2, default); "
       "files converted by navee carry navee.tokenizer.pre_steps instead",
       where, pre);
}

std::vector<std::string> PreTokenizer::split(std::string_view text) const {
  std::vector<std::string> pieces;
  if (text.empty()) return pieces;
  pieces.emplace_back(text);
  for (const auto& step : steps_) step->apply(pieces);
  return pieces;
}

}  // namespace navee::tokenizer_detail
