// An operation: a long job (GT fusion, sequence registration) that a call
// starts and callers poll or cancel. The store keeps its request and outcome
// as opaque bytes (serialized google.protobuf.Any): it knows kinds, states
// and leases, not what a job computes.
#pragma once

#include <cstdint>
#include <string>

#include "common/strings/vocabulary.h"

namespace gtbench {

enum class OperationState { kQueued, kRunning, kSucceeded, kFailed, kCancelled };
// Proto numbers: gtbench.v1.OperationState.
inline constexpr Vocabulary<OperationState, 5> kOperationStates{
    "operation state",
    {{{OperationState::kQueued, "queued", 1},
      {OperationState::kRunning, "running", 2},
      {OperationState::kSucceeded, "succeeded", 3},
      {OperationState::kFailed, "failed", 4},
      {OperationState::kCancelled, "cancelled", 5}}}};

inline bool IsDone(OperationState state) {
  return state == OperationState::kSucceeded || state == OperationState::kFailed ||
         state == OperationState::kCancelled;
}

struct Operation {
  int64_t id = 0;
  std::string kind;
  std::string creator;  // principal name
  OperationState state = OperationState::kQueued;
  double progress = 0;
  std::string stage;
  std::string request;   // serialized Any
  std::string response;  // serialized Any; succeeded only
  int error_code = 0;    // absl/grpc code number; failed or cancelled
  std::string error_message;
  int attempts = 0;
  bool cancel_requested = false;
  int64_t create_time_ns = 0;
  int64_t update_time_ns = 0;
  int64_t end_time_ns = 0;
};

}  // namespace gtbench
