// The deepseek-vl2 prompt template through the converted tokenizer: the golden prompt_ids.txt of every
// DeepSeek-VL2 case (BOS, "<|User|>: ", n_image_tokens x <image>, the question and "\n\n<|Assistant|>:"),
// and the template chosen from the model's navee.prompt_template key.

#include "support/error_text.hpp"
#include "support/shared_data.hpp"

#include <navee/gguf/reader.hpp>
#include <navee/gguf/writer.hpp>
#include <navee/hf/tokenizer_json.hpp>
#include <navee/model/prompt_template.hpp>
#include <navee/model/tokenizer.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace navee::hf {
namespace {

struct DsModel {
  std::vector<std::byte> bytes;
  std::shared_ptr<const gguf::Reader> reader;
};

DsModel deepseek_tokenizer_file(const char* prompt_template) {
  gguf::Writer w;
  w.set_string("general.architecture", "deepseek");
  if (prompt_template != nullptr) w.set_string("navee.prompt_template", prompt_template);
  write_bpe_tokenizer(w, read_hf_bpe_tokenizer(test::shared_path("fixtures/models/deepseek-vl2/tiny-dsvl2-mha"), 768));
  DsModel m;
  m.bytes = w.to_bytes();
  m.reader = gguf::Reader::from_bytes(m.bytes, "dsvl2.gguf");
  return m;
}

TEST(PromptDeepseekVl2, TemplateText) {
  // The reference strips the whole content ("<image>\n" + question), not the question alone.
  EXPECT_EQ(apply_prompt_template(PromptTemplate::DeepseekVl2, "  Is it red?\n", true),
            "<|User|>: <image>\n  Is it red?\n\n<|Assistant|>:");
  EXPECT_EQ(apply_prompt_template(PromptTemplate::DeepseekVl2, " <image> Is it red? ", true),
            "<|User|>: <image> Is it red?\n\n<|Assistant|>:");
  EXPECT_EQ(apply_prompt_template(PromptTemplate::DeepseekVl2, "What color?", false), "<|User|>: What color?\n\n<|Assistant|>:");
  EXPECT_EQ(prompt_template_from_name("deepseek-vl2"), PromptTemplate::DeepseekVl2);
  EXPECT_EQ(prompt_template_name(PromptTemplate::DeepseekVl2), "deepseek-vl2");
}

TEST(PromptDeepseekVl2, MatchesEveryGoldenPrompt) {
  NAVEE_REQUIRE_SHARED("fixtures/models/deepseek-vl2/tiny-dsvl2-mha/tokenizer.json");
  NAVEE_REQUIRE_SHARED("golden/deepseek_vl2/tiny-dsvl2-mha/tile336/prompt_ids.txt");
  const auto m = deepseek_tokenizer_file("deepseek-vl2");
  const Tokenizer tok = Tokenizer::from_gguf(*m.reader);
  const int32_t image_id = tok.encode("<image>", {false, false, false}).at(0);
  EXPECT_EQ(image_id, 742);
  for (const char* ckpt : {"tiny-dsvl2-mha", "tiny-dsvl2-mla"}) {
    for (const char* image : {"tile336", "road1280x720", "portrait450x1000"}) {
      const std::string dir = std::string("golden/deepseek_vl2/") + ckpt + "/" + image + "/";
      const auto meta = nlohmann::json::parse(test::read_text_file(test::shared_path(dir + "meta.json")));
      const auto chunks = tokenize_prompt(
          tok, apply_prompt_template(PromptTemplate::DeepseekVl2, "Is there a pedestrian in front of the car?", true));
      const auto ids = expand_image_chunks(chunks, image_id, {meta["n_image_tokens"].get<int64_t>()});
      EXPECT_EQ(ids, test::read_ids_file(test::shared_path(dir + "prompt_ids.txt"))) << dir;
    }
    const std::string text = std::string("golden/deepseek_vl2/") + ckpt + "/text/prompt_ids.txt";
    const auto chunks =
        tokenize_prompt(tok, apply_prompt_template(PromptTemplate::DeepseekVl2, "What color is the traffic light?", false));
    EXPECT_EQ(expand_image_chunks(chunks, image_id, {}), test::read_ids_file(test::shared_path(text))) << text;
  }
  EXPECT_NE(test::error_of([&] { expand_image_chunks(tokenize_prompt(tok, "<image>"), image_id, {}); })
                .find("image 1 has no token count"),
            std::string::npos);
}

TEST(PromptDeepseekVl2, TemplateComesFromTheModelUnlessGiven) {
  NAVEE_REQUIRE_SHARED("fixtures/models/deepseek-vl2/tiny-dsvl2-mha/tokenizer.json");
  const auto ds = deepseek_tokenizer_file("deepseek-vl2");
  EXPECT_EQ(choose_prompt_template("", *ds.reader), PromptTemplate::DeepseekVl2);
  EXPECT_EQ(choose_prompt_template("raw", *ds.reader), PromptTemplate::Raw);
  const auto plain = deepseek_tokenizer_file(nullptr);
  EXPECT_EQ(choose_prompt_template("", *plain.reader), PromptTemplate::Vicuna);  // LLaVA files carry no key
  EXPECT_NE(test::error_of([&] { choose_prompt_template("chatml", *ds.reader); }).find("--template 'chatml'"),
            std::string::npos);
  const auto odd = deepseek_tokenizer_file("zephyr");
  EXPECT_NE(test::error_of([&] { prompt_template_of_model(*odd.reader); }).find("navee.prompt_template is 'zephyr'"),
            std::string::npos);
}

}  // namespace
}  // namespace navee::hf
