// fapx: MPEG-4 facial animation codec and player. Exit codes: cli/app_support.h (kExitCodes).
#include <algorithm>
#include <exception>
#include <iostream>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "cli/app_support.h"
#include "cli/verbs.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/error_kinds.h"
#include "fapx/version.h"

namespace {

using fapx::cli::ExitCode;

int code(ExitCode c) { return static_cast<int>(c); }

std::string version_text() {
  const fapx::api::Version v = fapx::api::bitstream_version();
  const std::string bitstream = std::to_string(v.major) + "." + std::to_string(v.minor);
  const std::string oldest = std::to_string(v.major) + ".0";
  return std::string("fapx ") + fapx::api::library_version() + "\n.fapx bitstream: writes " +
         (v.minor == 0 ? bitstream : oldest + " to " + bitstream) +
         " (each stream the lowest that holds what it uses), reads " +
         (v.minor == 0 ? bitstream : oldest + " to " + bitstream) +
         "\n.fap tracks: reads 2.0, 2.1 and 2.2; writes the version of the track read" +
         "\nmpeg4 baseline streams (ISO/IEC 14496-2 FBA, --codec mpeg4): reads and writes" +
         "\ndefault codebook: " + fapx::api::hex(fapx::api::default_codebook_hash()) +
         " (64-bit FNV-1a of its .fapp bytes)";
}

void add_help_command(CLI::App& app) {
  auto verb = std::make_shared<std::string>();
  auto* command = app.add_subcommand("help", "Show the verbs, or one verb's options");
  command->add_option("verb", *verb, "the verb to describe");
  command->callback([&app, verb] {
    if (verb->empty()) {
      // Not app.help(): that describes the verb being run, here `help` itself.
      std::cout << app.get_formatter()->make_help(&app, "fapx", CLI::AppFormatMode::Normal);
      return;
    }
    const std::vector<std::string> verbs = fapx::cli::verb_names(app);
    if (std::find(verbs.begin(), verbs.end(), *verb) == verbs.end()) {
      throw fapx::UsageError(
          "help: " + fapx::cli::diagnose_unknown_words(app, std::vector<std::string>{*verb}));
    }
    std::cout << app.get_subcommand(*verb)->help("fapx");
  });
}

}  // namespace

int main(int argc, char** argv) {
  fapx::start_standard_output();
  CLI::App app{"fapx: MPEG-4 facial animation (FAP) codec and player"};
  app.name("fapx");
  app.require_subcommand(1);
  app.set_version_flag("--version", version_text,
                       "Print the version, the bitstream versions read and written, and the "
                       "default codebook's hash");
  // Every option added below shows its default value in --help.
  app.option_defaults()->always_capture_default();
  std::string exit_footer = "\nExit codes:";
  for (const fapx::cli::ExitCodeRow& row : fapx::cli::kExitCodes)
    exit_footer += "  " + std::to_string(code(row.code)) + " " + std::string(row.name);
  app.footer(exit_footer + "\n`fapx help VERB` shows the options of a verb.");
  fapx::cli::add_info_command(app);
  fapx::cli::add_import_command(app);
  fapx::cli::add_learn_command(app);
  fapx::cli::add_synth_command(app);
  fapx::cli::add_encode_command(app);
  fapx::cli::add_decode_command(app);
  fapx::cli::add_stats_command(app);
  fapx::cli::add_send_command(app);
  fapx::cli::add_compare_command(app);
  fapx::cli::add_play_command(app);
  fapx::cli::add_render_command(app);
  fapx::cli::add_export_command(app);
  fapx::cli::add_speak_command(app);
  add_help_command(app);
  // A required argument has no default, and an empty list is no default worth showing.
  for (CLI::App* verb : app.get_subcommands([](CLI::App*) { return true; })) {
    for (CLI::Option* opt : verb->get_options([](CLI::Option*) { return true; })) {
      if (opt->get_required() || opt->get_default_str() == "[]") opt->default_str("");
    }
  }

  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (!args.empty() && args[0] == "--generate") return fapx::cli::run_generate(app, args);
    app.parse(argc, argv);
    fapx::finish_standard_output();  // a verb whose output was lost does not exit 0
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    std::string message = fapx::cli::diagnose_unknown_words(app, args);
    if (message.empty()) {
      if (dynamic_cast<const CLI::RequiredError*>(&e) && args.empty()) {
        message = "a verb is required (fapx help lists the verbs)";
      } else {
        message = e.what();
        // Name the verb the message is about.
        const std::vector<std::string> verbs = fapx::cli::verb_names(app);
        for (const std::string& word : args) {
          if (std::find(verbs.begin(), verbs.end(), word) == verbs.end()) continue;
          message = word + ": " + message;
          break;
        }
      }
    }
    std::cerr << "fapx: " << message << "\n";
    return code(ExitCode::kUsage);
  } catch (const fapx::UsageError& e) {
    std::cerr << "fapx: " << e.what() << "\n";
    return code(ExitCode::kUsage);
  } catch (const fapx::OutputError& e) {
    std::cerr << "fapx: " << e.what() << "\n";
    return code(ExitCode::kOutput);
  } catch (const fapx::Error& e) {
    std::cerr << "fapx: " << e.what() << "\n";
    return code(ExitCode::kInput);
  } catch (const std::bad_alloc&) {
    std::cerr << "fapx: out of memory (in a step that does not say what it was allocating)\n";
    return code(ExitCode::kInput);
  } catch (const std::exception& e) {
    std::cerr << "fapx: internal error: " << e.what() << "\n";
    return code(ExitCode::kInternal);
  }
  return code(ExitCode::kSuccess);
}
