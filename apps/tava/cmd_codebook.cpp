// `tava codebook`: the codebook of every CSV tava writes (libs/study codebook.hpp), as Markdown; `--update FILE`
// rewrites FILE's codebook blocks (docs/data.md) from it and `--check FILE` fails when they differ.
#include <iostream>

#include "cli.hpp"
#include "tava/core/error.hpp"
#include "tava/study/codebook.hpp"
#include "tava/study/files.hpp"
#include "tava/study/prior_file.hpp"

namespace tava::cli {

void add_codebook_command(CLI::App& app) {
  struct Options {
    std::string check, update;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("codebook",
                                 "the codebook of every CSV tava writes (column, type, unit, allowed values, meaning)");
  cmd->add_option("--check", opt->check, "fail (exit 2) when FILE's codebook blocks differ from the codebook");
  cmd->add_option("--update", opt->update,
                  "rewrite FILE's codebook blocks (<!-- codebook NAME --> … <!-- /codebook -->)");
  cmd->add_flag("--json", opt->json, "print the codebook as one Data Package (JSON) instead of Markdown");
  cmd->callback([opt] {
    const auto tables = study::all_codebooks();
    if (!opt->check.empty() || !opt->update.empty()) {
      const std::string& file = opt->check.empty() ? opt->update : opt->check;
      const std::string text = study::read_text_file(file);
      const std::string updated = study::update_codebook_blocks(text, tables);
      if (!opt->update.empty()) {
        if (updated != text) study::write_file_atomic(file, updated);
        std::cout << file << (updated == text ? ": up to date\n" : ": updated\n");
      } else if (updated != text) {
        throw InvalidInput("--check: " + file +
                           "'s codebook blocks differ from the column tables; run tava codebook --update " + file);
      } else {
        std::cout << file << ": the codebook blocks match the column tables\n";
      }
      return;
    }
    if (opt->json) {
      std::cout << study::datapackage("tava-codebook", tables).dump(2) << "\n";
      return;
    }
    for (const auto& t : tables)
      std::cout << "## " << t.file << "\n\n" << t.description << "\n\n" << study::codebook_markdown(t) << "\n";
  });
}

}  // namespace tava::cli
