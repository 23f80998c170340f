// D3QNLearner's files: checkpoints (weights + sidecar), warm starts, resume files; and
// load_d3qn_checkpoint, which D3QNPolicy reads checkpoints with.
#include "players/d3qn.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <ATen/ATen.h>
#include <c10/core/InferenceMode.h>
#include <torch/nn/utils/clip_grad.h>
#include <torch/optim/adam.h>
#include <torch/serialize.h>

#include "arena/thread_pool.h"
#include "core/atomic_file.h"
#include "players/binary_io.h"
#include "players/blas_info.h"
#include "players/compute_threads.h"
#include "players/replay_files.h"

namespace uavarena {
namespace {

using binary::get;
using binary::get_section;
using binary::put;
using binary::put_section;

constexpr char kResumeMagic[8] = {'U', 'A', 'V', 'D', '3', 'Q', 'N', 'R'};
// Version 2 keeps the replay's rows in segment files beside the resume file
// (players/replay_files.h); version 1 held them inline and is still read.
constexpr uint32_t kResumeVersion = 2;
constexpr size_t kResumeHeaderBytes = 8 + 4 + 8 + 8;

std::string first_line(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

nlohmann::json rng_json(const std::mt19937_64& rng) {
  std::ostringstream out;
  out << rng;
  return out.str();
}

}  // namespace

void D3QNLearner::save(const std::string& path, const nlohmann::json& sidecar) {
  if (!sidecar.is_object())
    throw std::invalid_argument("D3QNLearner::save: sidecar must be an object");
  CheckpointFiles files = checkpoint_files(path);
  std::filesystem::path parent = std::filesystem::path(files.weights).parent_path();
  if (!parent.empty()) {
    std::error_code ignored;
    std::filesystem::create_directories(parent, ignored);  // write_file_atomic reports failures
  }
  std::string weights = module_bytes(online_);
  nlohmann::json out = sidecar;
  out["format"] = kCheckpointFormat;
  out["format_version"] = kCheckpointVersion;
  out["obs_dim"] = obs_dim_;
  out["num_actions"] = num_actions_;
  out["hidden_sizes"] = config_.hidden_sizes;
  out["legal_actions_offset"] = legal_offset_;
  out["env_steps"] = env_steps_;
  out["updates"] = updates_;
  out["d3qn_config"] = config_.to_json();
  out["weights_file"] = std::filesystem::path(files.weights).filename().string();
  out["weights_bytes"] = weights.size();
  out["weights_fnv1a64"] = hex64(fnv1a64(weights));
  write_file_atomic(files.weights, weights);
  write_file_atomic(files.sidecar, out.dump(2) + "\n");
}

D3QNCheckpoint load_d3qn_checkpoint(const std::string& path, int64_t expected_obs_dim,
                                    int64_t expected_num_actions) {
  CheckpointFiles files = checkpoint_files(path);
  const std::string& sc_path = files.sidecar;
  SidecarInfo info =
      parse_checkpoint_sidecar(read_file(sc_path), sc_path, expected_obs_dim, expected_num_actions);
  const int64_t obs_dim = info.obs_dim, num_actions = info.num_actions;
  const std::vector<int64_t>& hidden = info.hidden_sizes;
  const int64_t expected_bytes = info.weights_bytes;
  const std::string& expected_hash = info.weights_fnv1a64;
  nlohmann::json& sc = info.json;

  const std::string bytes = read_file(files.weights);
  if (static_cast<int64_t>(bytes.size()) != expected_bytes) {
    throw FileError(files.weights + ": is " + std::to_string(bytes.size()) + " bytes but " +
                    sc_path + " records " + std::to_string(expected_bytes) +
                    " (truncated or replaced)");
  }
  const std::string hash = hex64(fnv1a64(bytes));
  if (hash != expected_hash) {
    throw FileError(files.weights + ": checksum mismatch (FNV-1a 64 is " + hash + ", " + sc_path +
                    " records " + expected_hash +
                    "): corrupt, or not the weights this sidecar describes");
  }
  D3QNCheckpoint ckpt;
  try {
    ckpt.network =
        network_from_bytes(bytes, obs_dim, num_actions, hidden, info.legal_actions_offset);
  } catch (const std::exception& e) {
    throw FileError(files.weights + ": " + e.what());
  }
  ckpt.network->eval();
  ckpt.sidecar = std::move(sc);
  return ckpt;
}

nlohmann::json D3QNLearner::load(const std::string& path) {
  D3QNCheckpoint ckpt = load_d3qn_checkpoint(path, obs_dim_, num_actions_);
  if (ckpt.network->hidden_sizes() != config_.hidden_sizes) {
    throw FileError(checkpoint_files(path).sidecar + ": hidden_sizes " +
                    shape_text(ckpt.network->hidden_sizes()) + " do not match the learner's " +
                    shape_text(config_.hidden_sizes));
  }
  if (ckpt.network->legal_actions_offset() != legal_offset_) {
    throw FileError(checkpoint_files(path).sidecar + ": legal_actions_offset " +
                    std::to_string(ckpt.network->legal_actions_offset()) +
                    " does not match the learner's " + std::to_string(legal_offset_) +
                    " (trained with another obs.action_mask)");
  }
  sync_q_network(online_, ckpt.network, 1.0);
  sync_q_network(target_, ckpt.network, 1.0);
  return ckpt.sidecar;
}

nlohmann::json D3QNLearner::load_mapped(const std::string& path, const ObservationLayout& layout) {
  const std::string sc_path = checkpoint_files(path).sidecar;
  D3QNCheckpoint ckpt = load_d3qn_checkpoint(path, -1, num_actions_);
  const std::string role = ckpt.sidecar.value("role", std::string());
  if (role != role_name(layout.role()))
    throw FileError(sc_path + ": a warm start for the " + role_name(layout.role()) +
                    " needs a checkpoint of that role (this one plays the " +
                    (role.empty() ? "?" : role) + ")");
  if (ckpt.network->hidden_sizes() != config_.hidden_sizes)
    throw FileError(sc_path + ": hidden_sizes " + shape_text(ckpt.network->hidden_sizes()) +
                    " do not match the learner's " + shape_text(config_.hidden_sizes));
  const ObservationLayout parent(layout.role(), spec_from_sidecar(ckpt.sidecar, sc_path));
  if (parent.size() != ckpt.network->obs_dim())
    throw FileError(sc_path +
                    ": observation layout in the sidecar does not match the network input");
  std::vector<int> column;  // input of the parent -> input here
  if (auto why = map_layout(parent, layout, &column))
    throw FileError(sc_path +
                    ": cannot map the parent's observation layout onto this one: " + *why);
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> dst = online_->parameters(), src = ckpt.network->parameters();
  if (dst.size() != src.size()) throw FileError(sc_path + ": architectures differ");
  for (size_t i = 0; i < dst.size(); ++i) {
    if (i == 0) {  // the first layer's weight [hidden, inputs]
      dst[i].zero_();
      for (int64_t from = 0; from < parent.size(); ++from)
        dst[i].select(1, column[from]).copy_(src[i].select(1, from));
    } else {
      dst[i].copy_(src[i]);
    }
  }
  sync_q_network(target_, online_, 1.0);
  return ckpt.sidecar;
}

void D3QNLearner::save_resume(const std::string& path, const nlohmann::json& caller_state) {
  nlohmann::json header = {{"format", "uavarena-d3qn-resume"},
                           {"obs_dim", obs_dim_},
                           {"num_actions", num_actions_},
                           {"hidden_sizes", config_.hidden_sizes},
                           {"legal_actions_offset", legal_offset_},
                           {"replay_capacity", config_.replay_capacity},
                           {"n_step", config_.n_step},
                           {"prioritized", config_.prioritized},
                           {"batch_size", config_.batch_size},
                           {"env_steps", env_steps_},
                           {"updates", updates_},
                           {"rng", rng_json(rng_)},
                           {"d3qn_config", config_.to_json()},
                           {"caller_state", caller_state}};
  std::string payload;
  put_section(payload, header.dump());
  put_section(payload, module_bytes(online_));
  put_section(payload, module_bytes(target_));
  {
    std::ostringstream out;
    torch::save(*optimizer_, out);
    put_section(payload, out.str());
  }
  std::string replay_state;
  replay_->serialize_state(replay_state);
  put_section(payload, replay_state);
  put_section(payload, replay_files_.write(*replay_, path));  // the new rows, before the root

  std::string file(kResumeMagic, sizeof kResumeMagic);
  put<uint32_t>(file, kResumeVersion);
  put<uint64_t>(file, payload.size());
  put<uint64_t>(file, fnv1a64(payload));
  file += payload;
  write_file_atomic(path, file);
  replay_files_.prune();
}

nlohmann::json D3QNLearner::load_resume(const std::string& path) {
  const std::string bytes = read_file(path);
  if (bytes.size() < kResumeHeaderBytes || std::memcmp(bytes.data(), kResumeMagic, 8) != 0)
    throw FileError(path + ": not a D3QN resume file (bad magic)");
  const char* p = bytes.data() + 8;
  const char* end = bytes.data() + bytes.size();
  const uint32_t version = get<uint32_t>(p, end);
  if (version != kResumeVersion && version != 1) {
    throw FileError(path + ": resume format version " + std::to_string(version) +
                    " is not supported (this build reads " + std::to_string(kResumeVersion) + ")");
  }
  const uint64_t payload_size = get<uint64_t>(p, end);
  const uint64_t payload_hash = get<uint64_t>(p, end);
  if (payload_size != bytes.size() - kResumeHeaderBytes) {
    throw FileError(path + ": truncated or padded (header says " + std::to_string(payload_size) +
                    " payload bytes, file has " +
                    std::to_string(bytes.size() - kResumeHeaderBytes) + ")");
  }
  const std::string payload = bytes.substr(kResumeHeaderBytes);
  if (fnv1a64(payload) != payload_hash) throw FileError(path + ": checksum mismatch (corrupt)");

  try {
    p = payload.data();
    end = payload.data() + payload.size();
    nlohmann::json header = nlohmann::json::parse(get_section(p, end));
    auto check = [&](const char* key, const nlohmann::json& mine) {
      if (!header.contains(key) || header[key] != mine) {
        throw std::runtime_error(std::string(key) + " is " +
                                 (header.contains(key) ? header[key].dump() : "missing") +
                                 " in the file but " + mine.dump() + " in this learner");
      }
    };
    check("format", "uavarena-d3qn-resume");
    check("obs_dim", obs_dim_);
    check("num_actions", num_actions_);
    check("hidden_sizes", config_.hidden_sizes);
    // Resume files older than the legal-action flags have none.
    if (!header.contains("legal_actions_offset")) header["legal_actions_offset"] = -1;
    check("legal_actions_offset", legal_offset_);
    check("replay_capacity", config_.replay_capacity);
    check("n_step", config_.n_step);
    check("prioritized", config_.prioritized);
    check("batch_size", config_.batch_size);

    QNetwork online = network_from_bytes(get_section(p, end), obs_dim_, num_actions_,
                                         config_.hidden_sizes, legal_offset_);
    QNetwork target = network_from_bytes(get_section(p, end), obs_dim_, num_actions_,
                                         config_.hidden_sizes, legal_offset_);
    for (auto& param : target->parameters()) param.requires_grad_(false);
    target->eval();
    auto optimizer = std::make_unique<torch::optim::Adam>(
        online->parameters(),
        torch::optim::AdamOptions(config_.learning_rate).eps(config_.adam_epsilon));
    {
      std::istringstream in(get_section(p, end));
      try {
        torch::load(*optimizer, in);
      } catch (const std::exception& e) {
        throw std::runtime_error("cannot load optimizer state: " + first_line(e.what()));
      }
    }
    auto replay = std::make_unique<ReplayBuffer>(
        config_.replay_capacity, obs_dim_, config_.n_step, config_.gamma, config_.prioritized,
        config_.per_alpha, config_.per_epsilon, replay_->labelled());
    ReplayFiles replay_files;
    {
      const std::string section = get_section(p, end);
      const char* rp = section.data();
      if (version == 1) {
        replay->deserialize(rp, section.data() + section.size());
      } else {
        replay->deserialize_state(rp, section.data() + section.size());
      }
      if (rp != section.data() + section.size())
        throw std::runtime_error("trailing bytes after replay state");
      if (version >= 2) replay_files.read(get_section(p, end), path, *replay);
    }
    std::mt19937_64 rng;
    {
      std::istringstream in(header.at("rng").get<std::string>());
      in >> rng;
      if (!in) throw std::runtime_error("invalid rng state");
    }
    const int64_t env_steps = header.at("env_steps").get<int64_t>();
    const int64_t updates = header.at("updates").get<int64_t>();
    nlohmann::json caller_state = header.value("caller_state", nlohmann::json::object());

    // Commit.
    online_ = online;
    target_ = target;
    optimizer_ = std::move(optimizer);
    replay_ = std::move(replay);
    replay_files_ = std::move(replay_files);
    rng_ = rng;
    env_steps_ = env_steps;
    updates_ = updates;
    return caller_state;
  } catch (const FileError&) {
    throw;
  } catch (const std::exception& e) {
    throw FileError(path + ": invalid resume file: " + e.what());
  }
}

}  // namespace uavarena
