// fapx speak "TEXT": a speaking face, FAP frames and the sound, with espeak-ng. Owner: speech.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <string>

#include <unistd.h>

#include "cli/verbs.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/fap_file.h"
#include "player/face/face.h"
#include "player/face/visual_model.h"
#include "player/playback/window.h"
#include "speech/animate.h"
#include "speech/wav.h"

namespace fapx::cli {

namespace {

struct SpeakArgs {
  SpeakRequest request;
  std::string text;
  std::string text_file;
  std::string phonemes;
  std::string alphabet = "auto";
  std::string output;
  std::string wav;
  std::string phonemes_out;
  std::string face = "default";
  bool play = false;
  bool no_blinks = false, no_head = false, no_brows = false;
};

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open the text file");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.size() > 10'000'000) throw Error(path + ": more than 10 MB of text");
  return text;
}

void run_speak(SpeakArgs& args) {
  SpeakRequest& request = args.request;
  const int sources = !args.text.empty() + !args.text_file.empty() + !args.phonemes.empty();
  if (sources != 1) throw Error("fapx speak: give one of TEXT, --text-file or --phonemes");
  if (!args.text_file.empty())
    request.text = read_text_file(args.text_file);
  else
    request.text = args.text;
  request.phoneme_file = args.phonemes;
  request.alphabet = args.alphabet == "espeak"    ? PhonemeAlphabet::kEspeak
                     : args.alphabet == "arpabet" ? PhonemeAlphabet::kArpabet
                                                  : PhonemeAlphabet::kAuto;
  request.animate.blinks = !args.no_blinks;
  request.animate.head = !args.no_head;
  request.animate.brows = !args.no_brows;
  if (args.output.empty() && !args.play)
    throw Error("fapx speak: -o is required (a .fap file, '-' for standard output), or --play");
  if (!args.wav.empty() && !args.phonemes.empty())
    throw Error("fapx speak: --wav needs text (a phoneme file's sound is its recording)");
  const std::unique_ptr<Face> face = make_face(args.face);
  const SpeakResult result = speak_to_track(request, face->high_level_tables());

  if (!args.output.empty()) write_fap_file(args.output, result.track);
  if (!args.wav.empty()) write_wav_file(args.wav, result.speech.samples, result.speech.sample_rate);
  if (!args.phonemes_out.empty()) {
    write_file_atomically(args.phonemes_out,
                          [&](std::ostream& out) { write_phonemes(out, result.speech.phonemes); });
  }
  if (args.play) {
    // The window reads files: the track and the sound go to temporary files unless given.
    const std::filesystem::path dir = std::filesystem::temp_directory_path();
    const std::string tag = std::to_string(::getpid());
    PlayOptions play;
    play.face = args.face;
    play.input = args.output.empty() || args.output == "-" ? dir / ("fapx_speak_" + tag + ".fap")
                                                           : std::filesystem::path(args.output);
    if (play.input != args.output) write_fap_file(play.input, result.track);
    if (!result.speech.samples.empty()) {
      play.audio = args.wav.empty() || args.wav == "-" ? dir / ("fapx_speak_" + tag + ".wav")
                                                       : std::filesystem::path(args.wav);
      if (*play.audio != args.wav)
        write_wav_file(*play.audio, result.speech.samples, result.speech.sample_rate);
    }
    const auto remove_temporaries = [&] {
      std::error_code ec;
      if (play.input != args.output) std::filesystem::remove(play.input, ec);
      if (play.audio && *play.audio != args.wav) std::filesystem::remove(*play.audio, ec);
    };
    try {
      fapx::play(play);
    } catch (...) {
      remove_temporaries();
      throw;
    }
    remove_temporaries();
  }
}

}  // namespace

void add_speak_command(CLI::App& app) {
  auto args = std::make_shared<SpeakArgs>();
  auto* command = app.add_subcommand(
      "speak", "A speaking face from text (espeak-ng) or a timed phoneme file: .fap and .wav");
  command->add_option("TEXT", args->text, "the words to say");
  command->add_option("--text-file", args->text_file, "read the words from a UTF-8 file");
  command->add_option("--phonemes", args->phonemes,
                      "a timed phoneme file ('START END PHONEME' lines, seconds) instead of text");
  command->add_option("--alphabet", args->alphabet, "--phonemes names: auto, espeak or arpabet")
      ->check(CLI::IsMember({"auto", "espeak", "arpabet"}))
      ->capture_default_str();
  command->add_option("-o,--output", args->output, ".fap file to write ('-': standard output)");
  command->add_option("--wav", args->wav, "write the sound to this .wav file");
  command->add_option("--phonemes-out", args->phonemes_out,
                      "write espeak-ng's timed phonemes ('START END PHONEME' lines)");
  command->add_option("--voice", args->request.speak.voice, "espeak-ng voice")
      ->capture_default_str();
  command->add_option("--rate", args->request.speak.rate, "words per minute, 80..450")
      ->capture_default_str();
  command->add_option("--fps", args->request.animate.fps, "frames per second of the track")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  command
      ->add_option("--face", args->face,
                   "default, or a CANDIDE-3 .wfm file (its visemes are the mouth targets)")
      ->capture_default_str();
  command->add_option("--seed", args->request.animate.seed, "the blinks' timing")
      ->capture_default_str();
  command->add_flag("--no-blinks", args->no_blinks, "no blinks (FAPs 19, 20)");
  command->add_flag("--no-head", args->no_head, "no nods on stressed words (FAP 48)");
  command->add_flag("--no-brows", args->no_brows, "no raised brows on questions (FAPs 31-36)");
  command->add_flag("--play", args->play, "play it at once in a window, with the sound");
  command->callback([args] { run_speak(*args); });
}

}  // namespace fapx::cli
