// A full disk while a training checkpoint is written: the error names the file and "no space
// left on device", `latest` still names the previous complete checkpoint, and neither the
// partial checkpoint nor its temporary directory is left taking space.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <string>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/write_fault.h"
#include "vla/train/checkpoint.h"

namespace vla::train {
namespace {

namespace fs = std::filesystem;

// What a policy's save writes: a config and weights, through the same writers.
void save_tiny_policy(const fs::path& dir) {
  write_file_atomic(dir / "config.json", "{}\n");
  safetensors::save(dir / "model.safetensors", {{"w", torch::ones({64, 64})}}, {});
}

TEST(CheckpointWriteFault, LatestStaysOnTheLastCompleteCheckpoint) {
  const fs::path out = vla::testing::fresh_path("checkpoint_fault");
  TrainerState state;
  state.step = 1;
  const safetensors::NamedTensors tensors = {{"exp_avg/w", torch::zeros({64, 64})}};
  const fs::path first = write_checkpoint(out, save_tiny_policy, state, tensors, 3);
  state.step = 2;
  for (const std::string file : {"model.safetensors", "trainer_state.safetensors", kLatestName}) {
    SCOPED_TRACE(file);
    {
      ScopedWriteFault full([&](const fs::path& target, WriteStep, std::size_t) {
        return target.filename() == file ? ENOSPC : 0;
      });
      try {
        write_checkpoint(out, save_tiny_policy, state, tensors, 3);
        ADD_FAILURE() << "no error";
      } catch (const Error& e) {
        EXPECT_EQ(e.category(), ErrorCategory::kIo);
        EXPECT_NE(std::string(e.what()).find(file + "': no space left on device"),
                  std::string::npos)
            << e.what();
      }
    }
    EXPECT_EQ(latest_checkpoint(out), first);
    EXPECT_EQ(read_trainer_state(first).state.step, 1);
    EXPECT_FALSE(fs::exists(out / kCheckpointDir / ".step_000002.tmp"));
    if (file != kLatestName) {
      EXPECT_FALSE(fs::exists(out / kCheckpointDir / "step_000002"));
    }
  }
  // Space back: the same call completes.
  EXPECT_EQ(latest_checkpoint(out), first);
  const fs::path second = write_checkpoint(out, save_tiny_policy, state, tensors, 3);
  EXPECT_EQ(latest_checkpoint(out), second);
  EXPECT_EQ(read_trainer_state(second).state.step, 2);
}

}  // namespace
}  // namespace vla::train
