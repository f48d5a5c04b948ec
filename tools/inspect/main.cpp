// lic-inspect: decode sensor captures to text. Data on stdout, summaries on stderr.
#include "inspect_commands.hpp"
#include "licd/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"lic-inspect: decode sensor captures (CSV / JSON lines on stdout, summary on stderr)"};
  app.set_version_flag("--version", licd::version_text("lic-inspect"));
  app.require_subcommand(1);

  add_vlp16_commands(app);
  add_xsens_commands(app);

  CLI11_PARSE(app, argc, argv);
  return 0;
}
