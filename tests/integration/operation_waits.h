// Following an operation from a test: until it is done (WaitOperation, up to
// two minutes in all), or until a runner has claimed it.
#pragma once

#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "gtbench/v1/operations.grpc.pb.h"
#include "tests/integration/ingestion_reads.h"

namespace gtbench::testing {

inline v1::Operation WaitUntilDone(v1::OperationsService::Stub& operations,
                                   const std::string& token, const std::string& name) {
  v1::Operation op;
  for (int i = 0; i < 12; ++i) {
    v1::WaitOperationRequest wait;
    wait.set_name(name);
    wait.set_timeout_ms(10'000);
    auto context = ContextWithToken(token);
    EXPECT_TRUE(operations.WaitOperation(context.get(), wait, &op).ok());
    if (op.done()) break;
  }
  return op;
}

// The operation as last seen, RUNNING unless 10 s passed first.
inline v1::Operation WaitUntilRunning(v1::OperationsService::Stub& operations,
                                      const std::string& token, v1::Operation op) {
  v1::GetOperationRequest get;
  get.set_name(op.name());
  for (int i = 0; i < 200 && op.state() != v1::OPERATION_STATE_RUNNING; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    auto context = ContextWithToken(token);
    EXPECT_TRUE(operations.GetOperation(context.get(), get, &op).ok());
  }
  return op;
}

}  // namespace gtbench::testing
