// The house rules of the source tree, read from the code itself: every include allowed by the
// layer table of docs/ARCHITECTURE.md, no file of src/ over 600 lines, no function over 120.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace fs = std::filesystem;

namespace {

struct Violation {
  std::string where;  ///< file:line
  std::string what;
};

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The layer of each module, from the rows `| 3 | eval | ... |` of the architecture table.
std::map<std::string, int> read_layers(const fs::path& table) {
  std::map<std::string, int> layers;
  const std::regex row(R"(^\|\s*(\d+)\s*\|\s*([a-z_]+)\s*\|)");
  std::istringstream in(read_text(table));
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_search(line, m, row)) layers[m[2]] = std::stoi(m[1]);
  }
  return layers;
}

bool is_source(const fs::path& p) {
  const std::string e = p.extension().string();
  return e == ".h" || e == ".hpp" || e == ".cpp" || e == ".cc";
}

std::vector<fs::path> sources_under(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && is_source(e.path())) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

/// Where a module's files live: src/<name>, apps/<name>, or python/ for the Python module.
fs::path module_dir(const fs::path& root, const std::string& name, int layer) {
  if (name == "python") return root / "python";
  return root / (layer >= 6 ? "apps" : "src") / name;
}

/// Every `#include "m/..."` of a module m2 that the table does not allow (m2 must be a lower
/// layer), and every folder of src/ that the table does not name.
std::vector<Violation> include_violations(const fs::path& root, const std::map<std::string, int>& layers) {
  std::vector<Violation> out;
  if (fs::is_directory(root / "src"))
    for (const auto& e : fs::directory_iterator(root / "src"))
      if (e.is_directory() && !layers.count(e.path().filename().string()))
        out.push_back({"src/" + e.path().filename().string(), "a module that docs/ARCHITECTURE.md does not list"});
  const std::regex include(R"(^\s*#\s*include\s*\"([A-Za-z_0-9]+)/)");
  for (const auto& [name, layer] : layers) {
    for (const fs::path& file : sources_under(module_dir(root, name, layer))) {
      std::istringstream in(read_text(file));
      int n = 0;
      for (std::string line; std::getline(in, line);) {
        ++n;
        std::smatch m;
        if (!std::regex_search(line, m, include)) continue;
        const std::string used = m[1];
        const auto it = layers.find(used);
        if (it == layers.end() || used == name) continue;  // a library's own folder, or the module itself
        if (it->second < layer) continue;
        out.push_back({fs::relative(file, root).string() + ":" + std::to_string(n),
                       name + " (layer " + std::to_string(layer) + ") includes " + used + " (layer " + std::to_string(it->second) + ")"});
      }
    }
  }
  return out;
}

/// The text with comments, string and character literals blanked (line breaks kept).
std::string code_only(const std::string& s) {
  std::string out = s;
  enum { Code, Line, Block, Str, Chr, Raw } st = Code;
  std::string raw_end;
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i], d = i + 1 < s.size() ? s[i + 1] : '\0';
    auto blank = [&](size_t k) {
      if (out[k] != '\n') out[k] = ' ';
    };
    switch (st) {
      case Code:
        if (c == '/' && d == '/') st = Line, blank(i);
        else if (c == '/' && d == '*') st = Block, blank(i);
        else if (c == 'R' && d == '"' && (i == 0 || !std::isalnum(static_cast<unsigned char>(s[i - 1])))) {
          const size_t open = s.find('(', i + 2);
          raw_end = ")" + s.substr(i + 2, open - i - 2) + "\"";
          st = Raw;
        } else if (c == '"') st = Str;
        else if (c == '\'' && !(i > 0 && std::isxdigit(static_cast<unsigned char>(s[i - 1])))) st = Chr;  // not a digit separator
        break;
      case Line:
        if (c == '\n') st = Code;
        else blank(i);
        break;
      case Block:
        blank(i);
        if (c == '*' && d == '/') blank(i + 1), ++i, st = Code;
        break;
      case Str:
      case Chr:
        if (c == '\\') blank(i), blank(i + 1), ++i;
        else if (c == (st == Str ? '"' : '\'')) st = Code;
        else blank(i);
        break;
      case Raw:
        if (s.compare(i, raw_end.size(), raw_end) == 0) i += raw_end.size() - 1, st = Code;
        else blank(i);
        break;
    }
  }
  return out;
}

struct Function {
  int first_line = 0;
  int lines = 0;
};

/// The bodies of functions (free, member, or defined in a class) with their line counts:
/// a brace block opened outside any function whose head ends in a parameter list (and
/// qualifiers), not in a class, namespace, enum or initialiser.
std::vector<Function> functions(const std::string& text) {
  const std::string s = code_only(text);
  enum Kind { Scope, Body, Other };
  std::vector<std::pair<Kind, int>> stack;  // kind, line of the brace
  std::vector<Function> out;
  int line = 1;
  size_t head_start = 0;
  auto in_body = [&] { return std::any_of(stack.begin(), stack.end(), [](const auto& k) { return k.first != Scope; }); };
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '\n') ++line;
    if (c == ';' || c == '}') head_start = i + 1;
    if (c == '{') {
      Kind kind = Other;
      if (!in_body()) {
        std::string head = s.substr(head_start, i - head_start);
        // An access label before the head is not part of it.
        for (const char* label : {"public:", "private:", "protected:"}) {
          const size_t at = head.rfind(label);
          if (at != std::string::npos) head = head.substr(at + std::string(label).size());
        }
        static const std::regex scope(R"((^|[^A-Za-z0-9_])(namespace|class|struct|union|enum)([^A-Za-z0-9_][^()]*)?$)");
        static const std::regex extern_c(R"(extern\s*$)");
        static const std::regex function_head(R"(\)\s*(const|noexcept|override|final|mutable|&|&&|->[^;{}=]*|\s|throw\(\))*$)");
        const std::string trimmed = std::regex_replace(head, std::regex(R"(\s+)"), " ");
        const bool initialiser = trimmed.find('=') != std::string::npos && trimmed.find("operator") == std::string::npos &&
                                 trimmed.find("= default") == std::string::npos && trimmed.find("(") > trimmed.find('=');
        if (std::regex_search(trimmed, scope) || std::regex_search(trimmed, extern_c)) kind = Scope;
        else if (!initialiser && std::regex_search(trimmed, function_head)) kind = Body;
        else if (!initialiser && trimmed.find(')') != std::string::npos && trimmed.find(':') != std::string::npos)
          kind = Body;  // a constructor with a member-initialiser list
      }
      stack.emplace_back(kind, line);
      head_start = i + 1;
    } else if (c == '}' && !stack.empty()) {
      const auto [kind, start] = stack.back();
      stack.pop_back();
      if (kind == Body && !in_body()) out.push_back({start, line - start + 1});
    }
  }
  return out;
}

std::vector<Violation> size_violations(const fs::path& root, int max_file_lines, int max_function_lines) {
  std::vector<Violation> out;
  for (const char* top : {"src", "apps"}) {
    for (const fs::path& file : sources_under(root / top)) {
      const std::string text = read_text(file);
      const std::string rel = fs::relative(file, root).string();
      const int lines = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
      if (std::string(top) == "src" && lines > max_file_lines)
        out.push_back({rel, std::to_string(lines) + " lines (at most " + std::to_string(max_file_lines) + ")"});
      for (const Function& f : functions(text))
        if (f.lines > max_function_lines)
          out.push_back({rel + ":" + std::to_string(f.first_line),
                         "a function of " + std::to_string(f.lines) + " lines (at most " + std::to_string(max_function_lines) + ")"});
    }
  }
  return out;
}

std::string describe(const std::vector<Violation>& v) {
  std::string s;
  for (const Violation& x : v) s += "  " + x.where + ": " + x.what + "\n";
  return s;
}

const fs::path kRoot = ANTHESIS_SOURCE_DIR;

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

}  // namespace

TEST(Architecture, TheLayerTableNamesEveryModule) {
  const auto layers = read_layers(kRoot / "docs/ARCHITECTURE.md");
  ASSERT_GE(layers.size(), 13u);
  EXPECT_EQ(layers.at("core"), 1);
  EXPECT_EQ(layers.at("flower"), 2);
  EXPECT_EQ(layers.at("volume"), 2);
  EXPECT_EQ(layers.at("solid"), 4);
  for (const char* peer : {"procedural", "structure", "synth", "ct", "photo", "scan"}) EXPECT_EQ(layers.at(peer), 5) << peer;
  EXPECT_EQ(layers.at("anthesis"), 6);
}

TEST(Architecture, EveryIncludeGoesToALowerLayer) {
  const auto layers = read_layers(kRoot / "docs/ARCHITECTURE.md");
  const std::vector<Violation> v = include_violations(kRoot, layers);
  EXPECT_TRUE(v.empty()) << "includes the layer table of docs/ARCHITECTURE.md does not allow:\n" << describe(v);
}

TEST(Architecture, NoFileOver600LinesNoFunctionOver120) {
  const std::vector<Violation> v = size_violations(kRoot, 600, 120);
  EXPECT_TRUE(v.empty()) << describe(v);
}

// The checks themselves, on a small tree made here: a forbidden include is found, allowed ones
// are not, and a long function and a long file are seen.
TEST(Architecture, TheChecksCatchWhatTheyShould) {
  const anthesis::test::ScratchDir dir;
  const fs::path root = dir.path();
  write(root / "docs/ARCHITECTURE.md", "| layer | module | job |\n|---|---|---|\n| 1 | core | x |\n| 2 | flower | x |\n"
                                       "| 5 | ct | x |\n| 5 | photo | x |\n| 6 | anthesis | x |\n");
  write(root / "src/core/a.h", "#pragma once\n#include <vector>\n#include \"core/b.h\"\n");
  write(root / "src/flower/f.cpp", "#include \"core/a.h\"\n#include \"flower/f.h\"\n#include \"nlohmann/json.hpp\"\n");
  write(root / "src/ct/c.cpp", "#include \"flower/f.h\"\n#include \"core/a.h\"\n");
  write(root / "apps/anthesis/main.cpp", "#include \"ct/c.h\"\n#include \"commands.h\"\n");
  const auto layers = read_layers(root / "docs/ARCHITECTURE.md");
  EXPECT_TRUE(include_violations(root, layers).empty()) << describe(include_violations(root, layers));

  // A pipeline including its peer, core including flower, and a module the table lacks.
  write(root / "src/ct/d.cpp", "#include \"core/a.h\"\n  #  include \"photo/p.h\"\n");
  write(root / "src/core/e.cpp", "#include \"flower/f.h\"\n");
  write(root / "src/garden/g.cpp", "#include \"core/a.h\"\n");
  const std::vector<Violation> v = include_violations(root, layers);
  ASSERT_EQ(v.size(), 3u) << describe(v);
  EXPECT_EQ(v[0].where, "src/garden");
  EXPECT_EQ(v[1].where, "src/core/e.cpp:1");
  EXPECT_EQ(v[1].what, "core (layer 1) includes flower (layer 2)");
  EXPECT_EQ(v[2].where, "src/ct/d.cpp:2");
  EXPECT_EQ(v[2].what, "ct (layer 5) includes photo (layer 5)");

  // Function bodies: free, member, constructor with initialisers; not classes, namespaces,
  // enums or data tables; braces in strings and comments ignored.
  std::string body;
  for (int i = 0; i < 130; ++i) body += "  x += " + std::to_string(i) + ";  // {\n";
  const std::string code = "namespace a {\nstruct S {\n  int f() const {\n" + body + "  }\n  S() : x(1) {\n  }\n  int x;\n};\n"
                           "const int table[] = {\n" + body.substr(0, 20) + "};\nenum class E { A, B };\n"
                           "void g(int y) {\n  const char* s = \"}\";\n  if (y) {\n  }\n}\n}  // namespace a\n";
  const std::vector<Function> f = functions(code);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].first_line, 3);
  EXPECT_EQ(f[0].lines, 132);
  EXPECT_EQ(f[1].lines, 2);
  EXPECT_EQ(f[2].lines, 5);
  write(root / "src/core/long.cpp", code);
  std::string many;
  for (int i = 0; i < 601; ++i) many += "int v" + std::to_string(i) + ";\n";
  write(root / "src/core/many.h", many);
  const std::vector<Violation> s = size_violations(root, 600, 120);
  ASSERT_EQ(s.size(), 2u) << describe(s);
  EXPECT_EQ(s[0].where, "src/core/long.cpp:3");
  EXPECT_EQ(s[1].where, "src/core/many.h");
}
