#pragma once
// Many avatars sharing one model, stepped together (a social scene, a
// server): each avatar is a Retargeter, and one step() runs every avatar's
// network stage in one batched kernel call, so the per-avatar
// matrix-vector products of the GRUs become small matrix-matrix products
// (kernels/network_kernels.hpp: blocks of avatars in lockstep, one load of
// each weight column for the whole block). Each avatar's output equals a lone
// Retargeter's on the same input to float rounding (a block sums in another
// order: tests/engine/retargeter_batch_test.cpp).
//
// Capacity is fixed at construction (all memory is allocated then); avatars
// join (add) and leave (remove) between frames without allocating; step()
// allocates nothing, takes no lock and throws nothing. Not thread-safe: one
// batch per thread (two batches on two cores scale independently).
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "kernels/kernel_table.hpp"
#include "retargeter.hpp"

namespace deixis {

class RetargeterBatch {
 public:
  /// An avatar's handle: its slot, stable while it stays in the batch.
  using AvatarId = int;
  static constexpr AvatarId kNoAvatar = -1;

  /// `model` is shared read-only by every avatar of the batch.
  RetargeterBatch(std::shared_ptr<const ModelWeights> model, int capacity)
      : model_(std::move(model)), slots_(static_cast<std::size_t>(capacity > 0 ? capacity : 0)) {}

  int capacity() const noexcept { return static_cast<int>(slots_.size()); }
  int size() const noexcept { return size_; }

  /// A new avatar with its own configuration (roots, scales, hand); kNoAvatar
  /// when the batch is full or has no model. Between frames; no allocation.
  AvatarId add(const RetargeterConfig& config) noexcept {
    if (model_ == nullptr) return kNoAvatar;
    for (std::size_t k = 0; k < slots_.size(); ++k) {
      Slot& s = slots_[k];
      if (s.avatar) continue;
      s.avatar.emplace(model_, config);
      s.has_input = false;
      s.step.status = StepStatus::ok;
      ++size_;
      return static_cast<AvatarId>(k);
    }
    return kNoAvatar;
  }

  /// The avatar leaves; its id may be reused by a later add(). Between frames.
  void remove(AvatarId id) noexcept {
    if (!contains(id)) return;
    slots_[static_cast<std::size_t>(id)].avatar.reset();
    --size_;
  }

  bool contains(AvatarId id) const noexcept {
    return id >= 0 && id < capacity() && slots_[static_cast<std::size_t>(id)].avatar.has_value();
  }

  /// This frame's input for one avatar (as Retargeter::step takes it). An
  /// avatar without input this frame is not stepped (its last output stands).
  void set_input(AvatarId id, const TrackingSample_world& user, const Eigen::Vector3f& user_target_world,
                 const Eigen::Vector3f& avatar_target_world) noexcept {
    if (!contains(id)) return;
    Slot& s = slots_[static_cast<std::size_t>(id)];
    s.step.user = user;
    s.step.user_target_world = user_target_world;
    s.step.avatar_target_world = avatar_target_world;
    s.has_input = true;
  }

  /// A Retargeter owned elsewhere (one per Avatar of the pipeline) and its
  /// input for one frame, for step_together().
  struct Step {
    Retargeter* retargeter = nullptr;
    TrackingSample_world user;
    Eigen::Vector3f user_target_world = Eigen::Vector3f::Zero();
    Eigen::Vector3f avatar_target_world = Eigen::Vector3f::Zero();
    StepStatus status = StepStatus::ok;  ///< written by step_together
  };

  /// One frame for every avatar that has an input, as step_together() runs
  /// it. Inputs are consumed.
  void step() noexcept {
    run_in_chunks(capacity(), [this](int k) -> Step* {
      Slot& s = slots_[static_cast<std::size_t>(k)];
      if (!s.avatar || !s.has_input) return nullptr;
      s.step.retargeter = &*s.avatar;  // set here, so a moved batch stays right
      return &s.step;
    });
    for (Slot& s : slots_) s.has_input = false;
  }

  /// One frame for `count` Retargeters that are not in a batch, in chunks of
  /// avatars: each avatar's own work (features, windows), then the gating of
  /// the chunk's avatars whose targets moved in one call, the rest of the
  /// network of the chunk in one call, then each avatar's autoregressive row
  /// and effectors. Each output equals its own Retargeter::step's to float
  /// rounding. The Retargeters must be distinct; a chunk holds one model's
  /// avatars only. No allocation, no lock, nothing thrown.
  static void step_together(Step* steps, int count) noexcept {
    run_in_chunks(count, [steps](int k) { return &steps[k]; });
  }

  /// The last step's result for one avatar (rejected_invalid_setup for an id
  /// not in the batch).
  StepStatus status(AvatarId id) const noexcept {
    return contains(id) ? slots_[static_cast<std::size_t>(id)].step.status : StepStatus::rejected_invalid_setup;
  }

  /// The avatar itself (effectors, windows, config); `id` must be in the batch.
  const Retargeter& avatar(AvatarId id) const noexcept { return *slots_[static_cast<std::size_t>(id)].avatar; }
  const AvatarEffectors& effectors(AvatarId id) const noexcept { return avatar(id).effectors(); }

 private:
  struct Slot {
    std::optional<Retargeter> avatar;
    bool has_input = false;
    Step step;  ///< this frame's input and the last status
  };

  static constexpr int kChunk = 8;  ///< avatars per pass (a multiple of the kernels' blocks)

  /// The one chunk loop: `step_at(k)` is the k-th candidate's Step, or null
  /// to skip it. Chunks of kChunk avatars go through all four phases before
  /// the next chunk starts, so an avatar's windows and products (about
  /// 20 KB) are still in cache from one phase to the next.
  template <class StepAt>
  static void run_in_chunks(int count, StepAt step_at) noexcept {
    int k = 0;
    while (k < count) {
      GateArgs gate_args[kChunk];
      ForwardArgs forward_args[kChunk];
      Retargeter* in_step[kChunk];
      int stepping = 0, gating = 0;
      const ModelWeights* model = nullptr;
      for (; k < count && stepping < kChunk; ++k) {
        Step* s = step_at(k);
        if (s == nullptr) continue;
        Retargeter& r = *s->retargeter;
        const ModelWeights* own = r.model_.get();
        if (model != nullptr && own != model) break;  // another model: in the next chunk
        s->status = r.begin_step(s->user, s->user_target_world, s->avatar_target_world);
        if (s->status != StepStatus::ok) continue;
        model = own;
        if (r.gate_pending_) gate_args[gating++] = r.gate_args();
        forward_args[stepping] = r.forward_args();
        in_step[stepping++] = &r;
      }
      if (stepping == 0) continue;
      const NetworkKernels& kern = *in_step[0]->kernels_;
      if (gating > 0) kern.gate(model->packed, gate_args, gating);
      kern.forward(model->packed, forward_args, stepping);
      for (int j = 0; j < stepping; ++j) in_step[j]->finish_step();
    }
  }

  std::shared_ptr<const ModelWeights> model_;
  std::vector<Slot> slots_;
  int size_ = 0;
};

}  // namespace deixis
