// A world's closed-loop benchmark suite (World::suite): named task templates grouped into
// categories, each run from seeds the world picked so that the episode it resets uses that very
// template. Above sim the suite is plain data: an evaluator resets the env with each episode's
// seed and TaskSpec and judges it with World::judge, knowing nothing of the world's families.
//
// Contract: deterministic in (suite name, SuiteRequest); env.reset(episode.seed, episode.task)
// on an env of the world gives the instruction `episode.instruction` and the template
// `episode.template_id`.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "vla/sim/env.h"

namespace vla::sim {

struct SuiteRequest {
  int episodes_per_template = 3;
  int templates_per_category = 0;  // 0 = every template; fewer keeps smoke runs short
  std::uint64_t seed = 0;          // the seed stream the episodes are drawn from
  // Cued suites: episodes per adversarial class (tabletop "bell": per distractor sound kind).
  int episodes_per_class = 5;
  // The EnvOptions::settings the episodes will run with (tabletop: "bell_episode_s"), so a
  // suite can plan its episodes' timelines for the env they will run in.
  std::map<std::string, double> settings;
  // The EnvOptions::speech_bank the episodes will run with: cued suites that hear add a speech
  // class when there is one (tabletop "bell": adversarial_speech).
  std::string speech_bank;
};

// One task template: a family's instruction template in a category (e.g. "negation").
struct SuiteTemplate {
  std::string id;        // unique in the suite: "<category>/<family>#<template index>"
  std::string category;  // e.g. "atomic", "negation", "held_out_paraphrase"
  std::string family;    // the world's task target the env resets with
  std::size_t template_index = 0;
  bool held_out = false;  // a held-out paraphrase (InstructionSplit::kHeldOut)
  std::string text;       // the template with its placeholders
};

struct SuiteEpisode {
  std::string template_id, category;
  std::uint64_t seed = 0;
  TaskSpec task;            // target, held_out_instructions; the action interface is the caller's
  std::string instruction;  // what the env will say after reset
  // Cued suites (BenchmarkSuite::cued): when the cue the robot must wait for starts (tabletop
  // "bell": the bell's onset, s after reset); < 0 = no cue comes: the robot must not move.
  double cue_s = -1.0;
};

struct BenchmarkSuite {
  std::string name, description;
  std::vector<std::string> categories;  // in report order
  std::vector<SuiteTemplate> templates;
  std::vector<SuiteEpisode> episodes;  // per template, episodes_per_template of them
  // Every episode waits for a cue (SuiteEpisode::cue_s): the evaluator also measures false
  // starts (motion before the cue, or at all without one) and reaction times.
  bool cued = false;
  // One line each for the report: what the suite left out and why (tabletop "bell" without a
  // speech bank: no adversarial_speech).
  std::vector<std::string> notes;
};

}  // namespace vla::sim
