// `navee tokenize --model M.gguf --text STR`: the model's SentencePiece ids for a text, space-separated
// on one line (BOS as the model's add_bos flag says, unless --no-bos), or one "id<TAB>piece" per line
// with --show-pieces.

#include "cli_util.hpp"
#include "commands.hpp"

#include <navee/gguf/reader.hpp>
#include <navee/model/tokenizer.hpp>

#include <fmt/format.h>

#include <memory>
#include <string>

namespace navee::cli {
namespace {

struct TokenizeOptions {
  std::string model;
  std::string text;
  bool no_bos = false;
  bool show_pieces = false;
};

void run_tokenize(const TokenizeOptions& options) {
  const auto file = gguf::Reader::open(options.model);
  const Tokenizer tokenizer = Tokenizer::from_gguf(*file);

  Tokenizer::EncodeOptions encode;
  encode.add_bos = tokenizer.add_bos_default() && !options.no_bos;
  encode.add_eos = tokenizer.add_eos_default();
  encode.add_space_prefix = tokenizer.add_space_prefix_default();
  const auto ids = tokenizer.encode(options.text, encode);

  if (options.show_pieces) {
    for (const int32_t id : ids) fmt::print("{}\t{}\n", id, escape_for_terminal(tokenizer.piece(id)));
    return;
  }
  fmt::print("{}\n", fmt::join(ids, " "));
}

}  // namespace

void register_tokenize(CLI::App& app) {
  auto options = std::make_shared<TokenizeOptions>();
  CLI::App* cmd = app.add_subcommand("tokenize", "Print the token ids of a text under a model's tokenizer");
  cmd->add_option("--model,-m", options->model, "GGUF model whose tokenizer.ggml.* vocabulary to use")->required();
  cmd->add_option("--text,-t", options->text, "Text to tokenize (special-token text such as <s> stays literal)")
      ->required();
  cmd->add_flag("--no-bos", options->no_bos, "Do not prepend BOS even when the model asks for it");
  cmd->add_flag("--show-pieces", options->show_pieces, "Print one 'id<TAB>piece' line per token");
  cmd->callback([options] { run_tokenize(*options); });
}

}  // namespace navee::cli
