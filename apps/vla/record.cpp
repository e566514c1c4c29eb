// `vla record`: record datasets from a world's scripted expert — the seed-001 frame dataset
// (CSV + PNG, Table 4.1 composition by default) and/or closed-loop episodes in HDF5.
#include <iostream>
#include <string>

#include "commands.h"
#include "vla/core/error.h"
#include "vla/core/progress.h"
#include "vla/data/episode_recorder.h"
#include "vla/data/frame_recorder.h"

namespace vla::app {

void add_record_command(CLI::App& app) {
  struct Options {
    std::string task = "nav";
    std::string out;
    int frames = 0;
    int episodes = 0;
    std::uint64_t seed = 0;
    std::string interface = "json";
    int width = 128, height = 128;
    bool held_out = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "record", "Record a frame dataset (CSV + PNG) and/or expert episodes (HDF5)");
  cmd->add_option("--task", o->task, "world")->check(CLI::IsMember({"nav"}))->capture_default_str();
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option("--frames", o->frames,
                  "frame dataset size over all three targets, in Table 4.1 proportions "
                  "(default with no size flag: Table 4.1, 1050 frames)")
      ->check(CLI::Range(7, 1000000));
  cmd->add_option("--episodes", o->episodes,
                  "number of expert episodes wanted in OUT/episodes.hdf5 (resumes)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--seed", o->seed, "base seed")->capture_default_str();
  cmd->add_option("--interface", o->interface, "episode action interface: json or twist")
      ->check(CLI::IsMember({"json", "twist"}))
      ->capture_default_str();
  cmd->add_option("--width", o->width, "camera width")->check(CLI::Range(8, 1024));
  cmd->add_option("--height", o->height, "camera height")->check(CLI::Range(8, 1024));
  cmd->add_flag("--held-out", o->held_out, "frame instructions from the held-out paraphrases");
  cmd->callback([o] {
    sim::nav::NavConfig env;
    env.image_width = o->width;
    env.image_height = o->height;
    const bool frames = o->frames > 0 || o->episodes == 0;
    if (frames) {
      data::FrameRecorderOptions options;
      options.env = env;
      options.seed = o->seed;
      options.held_out_instructions = o->held_out;
      if (o->frames > 0) options.counts = data::FrameCounts::proportional(o->frames / 3);
      ProgressBar bar("frames", options.counts.total() * 3);
      options.progress = [&bar](int, int) { bar.advance(); };
      const auto recorded = data::record_frame_dataset(o->out, options);
      bar.finish();
      std::cout << "wrote " << recorded.size() << " frames and " << data::kFrameCsvName << " to "
                << o->out << "\n";
    }
    if (o->episodes > 0) {
      data::EpisodeRecorderOptions options;
      options.env = env;
      options.episodes = o->episodes;
      options.seed = o->seed;
      options.action_interface = sim::parse_action_interface(o->interface);
      ProgressBar bar("episodes", o->episodes);
      int successes = 0;
      options.on_episode = [&](int, const data::Episode& e) {
        successes += e.success ? 1 : 0;
        bar.set_field("success", successes);
        bar.advance();
      };
      const int total = data::record_episodes(o->out, options);
      bar.finish();
      std::cout << "episodes in " << o->out << "/" << data::kEpisodeIndexName << ": " << total
                << " (" << successes << " new successes)\n";
    }
  });
}

}  // namespace vla::app
