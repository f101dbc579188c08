/* cli_commands.h -- one function per subcommand; argv[0] is its name. */
#ifndef CLI_COMMANDS_H
#define CLI_COMMANDS_H

int cli_cmd_render(int argc, char **argv);
int cli_cmd_demo(int argc, char **argv);
int cli_cmd_preprocess(int argc, char **argv);
int cli_cmd_merge(int argc, char **argv);
int cli_cmd_info(int argc, char **argv);
int cli_cmd_sculpt(int argc, char **argv);
int cli_cmd_views(int argc, char **argv);
int cli_cmd_fit(int argc, char **argv);

#endif
