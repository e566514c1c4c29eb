#include "vla/audio/speech_bank.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "vla/audio/dsp.h"
#include "vla/audio/resample.h"
#include "vla/audio/wav.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/rng.h"

extern char** environ;

namespace vla::audio {
namespace {

namespace fs = std::filesystem;

constexpr const char* kManifest = "manifest.tsv";
constexpr const char* kManifestHeader = "# vla speech bank v1: file\tvoice\tpitch\tspeed\ttext";
constexpr const char* kInstall = "install espeak-ng (scripts/setup)";

constexpr std::array<const char*, 12> kVoices = {
    "en",       "en-us",    "en-gb", "en+m3",          "en+f2",      "en+f4",
    "en-us+m1", "en-us+f3", "en+m7", "en-gb-scotland", "en-gb-x-rp", "en+f5"};
constexpr std::array<const char*, 48> kWords = {
    "robot",  "table",  "kitchen", "window",   "yellow", "green",  "morning", "water",
    "seven",  "three",  "coffee",  "garden",   "paper",  "pencil", "orange",  "river",
    "music",  "doctor", "basket",  "simple",   "quiet",  "happy",  "little",  "number",
    "button", "camera", "station", "tomorrow", "dinner", "yes",    "no",      "maybe",
    "hello",  "thanks", "please",  "left",     "right",  "stop",   "go",      "red",
    "blue",   "cup",    "box",     "door",     "bell",   "phone",  "light",   "chair"};
constexpr std::array<const char*, 12> kSentences = {
    "please pick up the red cup", "put the tape in the bin",  "can you hear the bell",
    "move forward one meter",     "turn left and stop",       "where did I leave my keys",
    "the meeting starts at nine", "hello, how are you today", "open the door please",
    "it is going to rain later",  "bring me the blue box",    "thank you very much"};

std::string utterance(Rng& rng) {
  if (rng.bernoulli(0.4)) return kSentences[rng.uniform_int(0, kSentences.size() - 1)];
  const int words = static_cast<int>(rng.uniform_int(2, 7));
  std::string text;
  for (int w = 0; w < words; ++w) {
    if (w > 0) text += ' ';
    text += kWords[rng.uniform_int(0, kWords.size() - 1)];
  }
  return text;
}

// Runs espeak-ng with `args` (argv[0] included), its output sent to /dev/null; returns the exit
// status, or throws when it cannot start.
int run_espeak(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "espeak-ng", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc == ENOENT) {
    throw Error(
        ErrorCategory::kUnsupported,
        "audio: espeak-ng not found on PATH (the speech class needs it): " + std::string(kInstall));
  }
  if (rc != 0) {
    throw Error(ErrorCategory::kIo, "audio: cannot start espeak-ng: " + std::string(strerror(rc)));
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw Error(ErrorCategory::kIo, "audio: waitpid on espeak-ng failed");
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Cuts leading and trailing samples quieter than -50 dB of the peak (espeak pads utterances),
// keeping 20 ms either side, and scales the peak to 1.
void trim_and_normalize(std::vector<float>& x, int rate) {
  float peak = 0.0f;
  for (float v : x) peak = std::max(peak, std::abs(v));
  if (peak <= 0.0f) return;
  const float floor = peak * 0.00316f;
  std::size_t first = 0, last = x.size();
  while (first < x.size() && std::abs(x[first]) < floor) ++first;
  while (last > first && std::abs(x[last - 1]) < floor) --last;
  const std::size_t pad = static_cast<std::size_t>(0.02 * rate);
  first = first > pad ? first - pad : 0;
  last = std::min(x.size(), last + pad);
  x = std::vector<float>(x.begin() + first, x.begin() + last);
  dsp::normalize_peak(x);
}

std::string manifest_line(const SpeechClip& c) {
  return c.file + '\t' + c.voice + '\t' + std::to_string(c.pitch) + '\t' + std::to_string(c.speed) +
         '\t' + c.text + '\n';
}

}  // namespace

bool espeak_available() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (!dir.empty() && access((fs::path(dir) / "espeak-ng").c_str(), X_OK) == 0) return true;
  }
  return false;
}

SpeechBank build_speech_bank(const std::string& dir, int count, std::uint64_t seed) {
  if (count < 1) throw_invalid_argument("audio::build_speech_bank: count must be >= 1");
  if (!espeak_available()) {
    throw Error(
        ErrorCategory::kUnsupported,
        "audio: espeak-ng not found on PATH (the speech class needs it): " + std::string(kInstall));
  }
  fs::create_directories(dir);
  SpeechBank bank;
  std::string manifest = std::string(kManifestHeader) + '\n';
  const fs::path raw = fs::path(dir) / ".espeak_raw.wav";
  for (int i = 0; i < count; ++i) {
    Rng rng(mix_seed(seed, 0x5BEEC4 + static_cast<std::uint64_t>(i)));
    SpeechClip clip;
    clip.text = utterance(rng);
    clip.voice = kVoices[rng.uniform_int(0, kVoices.size() - 1)];
    clip.pitch = static_cast<int>(rng.uniform_int(20, 80));
    clip.speed = static_cast<int>(rng.uniform_int(120, 210));
    char name[32];
    std::snprintf(name, sizeof name, "%06d.wav", i);
    clip.file = name;
    const int rc =
        run_espeak({"espeak-ng", "-w", raw.string(), "-v", clip.voice, "-p",
                    std::to_string(clip.pitch), "-s", std::to_string(clip.speed), clip.text});
    if (rc != 0) {
      throw Error(ErrorCategory::kIo, "audio: espeak-ng exited with status " + std::to_string(rc) +
                                          " rendering '" + clip.text + "' (voice " + clip.voice +
                                          ")");
    }
    clip.audio = read_wav(raw.string(), 16000);
    trim_and_normalize(clip.audio.samples, clip.audio.sample_rate_hz);
    write_wav((fs::path(dir) / clip.file).string(), clip.audio);
    manifest += manifest_line(clip);
    bank.clips.push_back(std::move(clip));
  }
  fs::remove(raw);
  write_file_atomic(fs::path(dir) / kManifest, manifest);
  return bank;
}

SpeechBank load_speech_bank(const std::string& dir_in) {
  std::string dir = dir_in;
  if (!fs::is_regular_file(fs::path(dir) / kManifest) &&
      fs::is_regular_file(fs::path(dir) / "speech_bank" / kManifest)) {
    dir = (fs::path(dir) / "speech_bank").string();  // `vla sounds --out DIR --speech N`
  }
  const fs::path manifest_path = fs::path(dir) / kManifest;
  if (!fs::is_regular_file(manifest_path)) {
    throw Error(ErrorCategory::kBadFile,
                "audio: '" + dir + "' is not a speech bank (no " + kManifest +
                    "); build one with `vla sounds --speech N` or build_speech_bank");
  }
  std::stringstream lines(read_file(manifest_path));
  std::string line;
  if (!std::getline(lines, line) || line != kManifestHeader) {
    throw Error(ErrorCategory::kBadFile,
                manifest_path.string() + ": first line is not the speech bank header");
  }
  SpeechBank bank;
  for (int number = 2; std::getline(lines, line); ++number) {
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, '\t');) fields.push_back(cell);
    const std::string where = manifest_path.string() + ":" + std::to_string(number);
    if (fields.size() != 5) {
      throw Error(ErrorCategory::kBadFile, where + ": expected 5 tab-separated fields, got " +
                                               std::to_string(fields.size()));
    }
    SpeechClip clip;
    clip.file = fields[0];
    clip.voice = fields[1];
    try {
      clip.pitch = std::stoi(fields[2]);
      clip.speed = std::stoi(fields[3]);
    } catch (const std::exception&) {
      throw Error(ErrorCategory::kBadFile, where + ": pitch and speed must be integers");
    }
    clip.text = fields[4];
    if (clip.file.find('/') != std::string::npos || clip.file.empty()) {
      throw Error(ErrorCategory::kBadFile,
                  where + ": file '" + clip.file + "' is not a plain name");
    }
    try {
      clip.audio = read_wav((fs::path(dir) / clip.file).string(), 16000);
    } catch (const Error& e) {
      throw Error(ErrorCategory::kBadFile, where + ": " + e.what());
    }
    if (clip.audio.samples.empty()) {
      throw Error(ErrorCategory::kBadFile, where + ": clip '" + clip.file + "' is empty");
    }
    bank.clips.push_back(std::move(clip));
  }
  if (bank.clips.empty()) {
    throw Error(ErrorCategory::kBadFile, manifest_path.string() + ": the bank has no clips");
  }
  return bank;
}

std::vector<float> speech_waveform(const SpeechBank& bank, std::uint64_t seed, int sample_rate_hz) {
  if (bank.clips.empty()) throw_invalid_argument("audio: the speech bank has no clips");
  Rng rng(mix_seed(seed, 0x737065656368ULL));  // "speech"
  const auto last = static_cast<std::int64_t>(bank.clips.size()) - 1;
  const SpeechClip& clip = bank.clips[static_cast<std::size_t>(rng.uniform_int(0, last))];
  if (clip.audio.sample_rate_hz == sample_rate_hz) return clip.audio.samples;
  return resample(clip.audio, sample_rate_hz).samples;
}

}  // namespace vla::audio
