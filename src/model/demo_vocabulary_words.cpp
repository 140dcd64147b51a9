// The words of the demo vocabulary (demo_vocabulary.cpp).
//
// Why this list exists: the demo and the tests run random-weight models generated at build time, which
// have no trained vocabulary. Byte fallback alone would tokenise every prompt into single characters:
// prompts ten times longer than with LLaMA's vocabulary (so latencies would not mean what they say), and
// first-token scoring would compare "▁" against "▁" for every label. With these words as whole pieces,
// the prompt templates and the shipped task definitions tokenise as they do with LLaMA-2's vocabulary:
// one piece per word, and each label's first answer token is its own word.
//
// What is in it: the words of the prompt templates (src/model/prompt_template.cpp), of the shipped task
// questions and answers (config/tasks/*.yaml; the demo vocabulary test checks that every question word is
// here, so a new task cannot silently fall back to bytes) and about two hundred common English words.
// Each word is also added with its first letter in upper case, and both with and without the
// SentencePiece word mark; see demo_vocabulary.cpp.

#include <navee/model/demo_vocabulary.hpp>

#include <array>

namespace navee {
namespace {

using namespace std::string_view_literals;

constexpr auto kWords = std::to_array<std::string_view>({
    // Prompt templates: LLaVA's vicuna_v1 system prompt and roles, Mistral's [INST] ... [/INST].
    "a"sv, "chat"sv, "between"sv, "curious"sv, "human"sv, "and"sv, "an"sv, "artificial"sv, "intelligence"sv,
    "assistant"sv, "the"sv, "gives"sv, "helpful"sv, "detailed"sv, "polite"sv, "answers"sv, "to"sv, "questions"sv,
    "USER"sv, "ASSISTANT"sv, "INST"sv, "image"sv,

    // Task questions (config/tasks/*.yaml).
    "what"sv, "colour"sv, "color"sv, "is"sv, "traffic"sv, "light"sv, "showing"sv, "answer"sv, "with"sv, "one"sv,
    "word"sv, "or"sv, "if"sv, "no"sv, "lit"sv, "there"sv, "in"sv, "this"sv, "yes"sv, "such"sv, "as"sv, "car"sv,
    "truck"sv, "bus"sv, "motorcycle"sv, "person"sv,

    // Task labels and answer strings.
    "red"sv, "yellow"sv, "amber"sv, "green"sv, "off"sv, "dark"sv, "pedestrian"sv, "cyclist"sv, "vehicle"sv,
    "animal"sv,

    // Driving scenes.
    "lights"sv, "lamp"sv, "road"sv, "street"sv, "lane"sv, "crossing"sv, "crosswalk"sv, "intersection"sv,
    "sign"sv, "signal"sv, "stop"sv, "turn"sv, "left"sv, "right"sv, "ahead"sv, "front"sv, "behind"sv, "near"sv,
    "far"sv, "top"sv, "bottom"sv, "middle"sv, "side"sv, "cars"sv, "people"sv, "pedestrians"sv, "cyclists"sv,
    "vehicles"sv, "animals"sv, "bicycle"sv, "bike"sv, "dog"sv, "cat"sv, "horse"sv, "deer"sv, "bird"sv,
    "sky"sv, "scene"sv, "picture"sv, "photo"sv, "frame"sv, "camera"sv, "object"sv, "box"sv, "drive"sv,
    "driving"sv, "wait"sv, "slow"sv, "safe"sv, "walking"sv, "walk"sv,

    // Common English words.
    "be"sv, "of"sv, "that"sv, "have"sv, "I"sv, "it"sv, "for"sv, "not"sv, "on"sv, "he"sv, "you"sv, "do"sv,
    "at"sv, "but"sv, "his"sv, "by"sv, "from"sv, "they"sv, "we"sv, "say"sv, "her"sv, "she"sv, "will"sv, "my"sv,
    "all"sv, "would"sv, "their"sv, "so"sv, "up"sv, "out"sv, "about"sv, "who"sv, "get"sv, "which"sv, "go"sv,
    "me"sv, "when"sv, "make"sv, "can"sv, "like"sv, "time"sv, "just"sv, "him"sv, "know"sv, "take"sv, "into"sv,
    "year"sv, "your"sv, "good"sv, "some"sv, "could"sv, "them"sv, "see"sv, "other"sv, "than"sv, "then"sv,
    "now"sv, "look"sv, "only"sv, "come"sv, "its"sv, "over"sv, "think"sv, "also"sv, "back"sv, "after"sv,
    "use"sv, "two"sv, "three"sv, "four"sv, "how"sv, "our"sv, "work"sv, "first"sv, "well"sv, "way"sv, "even"sv,
    "new"sv, "want"sv, "because"sv, "any"sv, "these"sv, "give"sv, "day"sv, "most"sv, "us"sv, "are"sv, "was"sv,
    "were"sv, "been"sv, "has"sv, "had"sv, "does"sv, "did"sv, "am"sv, "here"sv, "where"sv, "why"sv, "many"sv,
    "much"sv, "more"sv, "less"sv, "very"sv, "none"sv, "each"sv, "every"sv, "both"sv, "few"sv, "same"sv,
    "different"sv, "small"sv, "large"sv, "big"sv, "little"sv, "long"sv, "short"sv, "high"sv, "low"sv,
    "old"sv, "young"sv, "great"sv, "own"sv, "last"sv, "next"sv, "early"sv, "late"sv, "possible"sv, "sure"sv,
    "maybe"sv, "please"sv, "thank"sv, "thanks"sv, "sorry"sv, "hello"sv, "okay"sv, "true"sv, "false"sv,
    "there's"sv, "it's"sv, "can't"sv, "don't"sv, "appears"sv, "seems"sv, "shows"sv, "visible"sv, "clearly"sv,
    "see"sv, "seen"sv, "looks"sv, "looking"sv, "color"sv, "colors"sv, "colours"sv, "white"sv, "black"sv,
    "blue"sv, "gray"sv, "grey"sv, "orange"sv, "bright"sv, "day"sv, "night"sv, "rain"sv, "wet"sv, "dry"sv,
    "under"sv, "above"sv, "below"sv, "through"sv, "across"sv, "along"sv, "around"sv, "down"sv, "again"sv,
    "still"sv, "never"sv, "always"sv, "often"sv, "should"sv, "must"sv, "may"sv, "might"sv, "need"sv,
    "find"sv, "tell"sv, "ask"sv, "show"sv, "try"sv, "call"sv, "keep"sv, "let"sv, "put"sv, "mean"sv,
    "help"sv, "move"sv, "moving"sv, "parked"sv, "waiting"sv, "standing"sv, "man"sv, "woman"sv, "child"sv,
    "children"sv, "group"sv, "world"sv, "place"sv, "thing"sv, "things"sv, "part"sv, "number"sv, "point"sv,
    "city"sv, "building"sv, "tree"sv, "trees"sv, "house"sv, "water"sv, "line"sv, "lines"sv, "marking"sv,
    "markings"sv, "pole"sv, "sidewalk"sv, "corner"sv, "view"sv, "answered"sv, "question"sv, "words"sv,
});

}  // namespace

std::span<const std::string_view> demo_vocabulary_words() { return kWords; }

}  // namespace navee
