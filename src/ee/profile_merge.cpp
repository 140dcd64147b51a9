// The union of shard profiles (navee profile merge, MPI ranks). Counts derive from samples, so merging is
// the union of samples; all the care goes into refusing parts that were not profiled the same way.

#include <navee/core/error.hpp>
#include <navee/ee/profile.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <tuple>
#include <unordered_map>

namespace navee {

namespace {

// Files hashed on both sides are the same files wherever they lie; unhashed ones must share the path.
bool same_file(const std::string& path_a, const std::string& sha_a, const std::string& path_b,
               const std::string& sha_b) {
  if (!sha_a.empty() || !sha_b.empty()) return sha_a == sha_b;
  return path_a == path_b;
}

std::string describe_file(const std::string& path, const std::string& sha) {
  return sha.empty() ? fmt::format("'{}'", path) : fmt::format("'{}' (sha256 {})", path, sha);
}

void check_compatible(const Profile& first, const std::string& first_name, const Profile& part,
                      const std::string& name) {
  const auto differ = [&](const std::string& what, const std::string& a, const std::string& b) {
    fail("cannot merge {} into {}: {} differs ({} vs {})", name, first_name, what, b, a);
  };
  const ModelIdentity &a = first.model, &b = part.model;
  if (!same_file(a.model_path, a.model_sha256, b.model_path, b.model_sha256))
    differ("model", describe_file(a.model_path, a.model_sha256), describe_file(b.model_path, b.model_sha256));
  if (!same_file(a.mmproj_path, a.mmproj_sha256, b.mmproj_path, b.mmproj_sha256))
    differ("mmproj", describe_file(a.mmproj_path, a.mmproj_sha256), describe_file(b.mmproj_path, b.mmproj_sha256));
  if (a.architecture != b.architecture) differ("model architecture", a.architecture, b.architecture);
  if (a.name != b.name) differ("model name", a.name, b.name);
  if (a.n_layers != b.n_layers) differ("model n_layers", std::to_string(a.n_layers), std::to_string(b.n_layers));
  if (!same_file(first.manifest_path, first.manifest_sha256, part.manifest_path, part.manifest_sha256))
    differ("manifest", describe_file(first.manifest_path, first.manifest_sha256),
           describe_file(part.manifest_path, part.manifest_sha256));
  if (first.prompt_template != part.prompt_template)
    differ("prompt template", first.prompt_template, part.prompt_template);
  if (first.n_layers != part.n_layers)
    differ("n_layers", std::to_string(first.n_layers), std::to_string(part.n_layers));
  if (first.records_total != part.records_total)
    differ("records_total", std::to_string(first.records_total), std::to_string(part.records_total));
  if (first.tasks.size() != part.tasks.size())
    differ("task count", std::to_string(first.tasks.size()), std::to_string(part.tasks.size()));
  for (size_t i = 0; i < first.tasks.size(); ++i) {
    const ProfileTask &ta = first.tasks[i], &tb = part.tasks[i];
    if (ta.id != tb.id) differ(fmt::format("task {}", i + 1), ta.id, tb.id);
    if (ta.labels != tb.labels)
      differ(fmt::format("labels of task '{}'", ta.id), fmt::format("{}", fmt::join(ta.labels, ", ")),
             fmt::format("{}", fmt::join(tb.labels, ", ")));
    if (ta.scoring != tb.scoring) differ(fmt::format("scoring of task '{}'", ta.id), ta.scoring, tb.scoring);
  }
}

// A complete set of residues of one count is the whole manifest: write it as a single run does.
std::vector<ShardSpec> normalized_shards(std::vector<ShardSpec> shards) {
  std::sort(shards.begin(), shards.end(),
            [](const ShardSpec& a, const ShardSpec& b) { return std::tie(a.count, a.index) < std::tie(b.count, b.index); });
  const int count = shards.front().count;
  const bool one_count = std::all_of(shards.begin(), shards.end(), [&](const ShardSpec& s) { return s.count == count; });
  if (one_count && static_cast<int64_t>(shards.size()) == count) return {ShardSpec{0, 1}};
  return shards;
}

}  // namespace

Profile merge_profiles(std::span<const Profile> parts, std::span<const std::string> sources) {
  if (parts.empty()) fail("profile merge: no profiles given");
  if (!sources.empty() && sources.size() != parts.size())
    fail("profile merge: {} names for {} profiles", sources.size(), parts.size());
  const auto name = [&](size_t i) { return sources.empty() ? fmt::format("part {}", i + 1) : sources[i]; };

  Profile merged = parts.front();
  merged.samples.clear();
  merged.latency.clear();
  merged.shards.clear();

  std::vector<std::pair<ShardSpec, size_t>> shard_owner;
  std::vector<std::pair<const SampleResult*, size_t>> samples;  // with the part each came from
  for (size_t i = 0; i < parts.size(); ++i) {
    const Profile& part = parts[i];
    if (i > 0) check_compatible(parts.front(), name(0), part, name(i));
    if (part.shards.empty()) fail("profile merge: {} lists no shards", name(i));
    for (const ShardSpec& s : part.shards) {
      for (const auto& [seen, owner] : shard_owner)
        if (seen == s) fail("profile merge: shard {}/{} is in both {} and {}", s.index, s.count, name(owner), name(i));
      shard_owner.emplace_back(s, i);
    }
    if (merged.latency.empty()) merged.latency = part.latency;
    for (const SampleResult& s : part.samples) samples.emplace_back(&s, i);
  }

  std::stable_sort(samples.begin(), samples.end(),
                   [](const auto& a, const auto& b) { return a.first->index < b.first->index; });
  std::unordered_map<std::string_view, size_t> id_position;
  merged.samples.reserve(samples.size());
  for (size_t k = 0; k < samples.size(); ++k) {
    const auto& [s, part] = samples[k];
    if (k > 0 && samples[k - 1].first->index == s->index)
      fail("profile merge: record {} ('{}') was profiled twice, in {} and {}", s->index, s->id,
           name(samples[k - 1].second), name(part));
    if (const auto [it, fresh] = id_position.emplace(s->id, k); !fresh)
      fail("profile merge: id '{}' is on two records, {} (in {}) and {} (in {})", s->id,
           samples[it->second].first->index, name(samples[it->second].second), s->index, name(part));
    merged.samples.push_back(*s);
  }
  if (static_cast<int64_t>(merged.samples.size()) > merged.records_total)
    fail("profile merge: {} samples but the manifest has {} records", merged.samples.size(), merged.records_total);

  std::vector<ShardSpec> shards;
  for (const auto& entry : shard_owner) shards.push_back(entry.first);
  merged.shards = normalized_shards(std::move(shards));
  return merged;
}

Profile merge_profiles(std::span<const Profile> parts) { return merge_profiles(parts, std::span<const std::string>{}); }

}  // namespace navee
