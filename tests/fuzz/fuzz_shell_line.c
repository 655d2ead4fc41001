/* fuzz_shell_line.c: libFuzzer target for the shell's line parser
 * (sh_run_line and its word splitter in src/cli/shell.c).
 *
 * shell.c is linked alone: the commands (shell_cmds.c) are replaced here by
 * one stand-in that records the words it is given, so that no input can
 * compute, write (save), read (load) or start gnuplot (plot).  The word
 * "nosuch" is an unknown command.  Properties, besides "no crash, no
 * undefined behaviour":
 *   - sh_run_line returns 0 or 1;
 *   - the words are those of an independent reading of the grammar (shell.c:
 *     the line trimmed of trailing newlines and blanks and of leading
 *     blanks; blanks separate words; '...' and "..." quote, and may touch
 *     other text; an unquoted '#' at the start of a word begins a comment;
 *     at most SH_MAXARGS words; an unbalanced quote is refused; a line of
 *     4096 bytes or more is refused);
 *   - the words, each written back quoted, parse to the same words. */
#include <fcntl.h>
#include <unistd.h>
#include "fuzz_check.h"
#include "shell.h"

static int recorded, nwords;
static char words[SH_MAXARGS][4096];

static int record(sh_session *s, int argc, char **argv)
{
    (void)s;
    CHECK(argc >= 1 && argc <= SH_MAXARGS && argv[argc] == NULL);
    recorded = 1;
    nwords = argc;
    for (int i = 0; i < argc; i++) {
        CHECK(strlen(argv[i]) < sizeof words[i]);
        strcpy(words[i], argv[i]);
    }
    return 0;
}

static const sh_command stand_in = {"*", "", "", "", record};

/* What shell_cmds.c provides, as far as shell.c needs it. */
const sh_command *sh_find_command(const char *name)
{
    return strcmp(name, "nosuch") == 0 ? NULL : &stand_in;
}

void sh_session_init(sh_session *s)
{
    memset(s, 0, sizeof *s);
}

void sh_session_free(sh_session *s)
{
    for (size_t i = 0; i < s->nlog; i++)
        free(s->log[i]);
    free(s->log);
    memset(s, 0, sizeof *s);
}

void sh_complete_init(const sh_session *s)
{
    (void)s;
}

/* The grammar, read independently: returns the number of words, -1 for an
 * unbalanced quote, -2 for too many words, -3 for a line too long. */
static int expected(const char *line, char out[][4096])
{
    size_t len = strlen(line);
    while (len && strchr("\n\r \t", line[len - 1]))
        len--;
    while (len && (*line == ' ' || *line == '\t'))
        line++, len--;
    if (len >= 4096)
        return -3;
    int n = 0;
    size_t i = 0;
    for (;;) {
        while (i < len && strchr(" \t\r\n", line[i]))
            i++;
        if (i == len || line[i] == '#')
            return n;
        if (n == SH_MAXARGS)
            return -2;
        size_t k = 0;
        char quote = 0;
        for (; i < len; i++) {
            char ch = line[i];
            if (quote && ch == quote)
                quote = 0;
            else if (quote)
                out[n][k++] = ch;
            else if (ch == '\'' || ch == '"')
                quote = ch;
            else if (strchr(" \t\r\n", ch))
                break;
            else
                out[n][k++] = ch;
        }
        if (quote)
            return -1;
        out[n++][k] = '\0';
    }
}

static int devnull = -1, fd2 = -1;
static sh_session session;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    devnull = open("/dev/null", O_WRONLY);
    fd2 = dup(2);
    CHECK(devnull >= 0 && fd2 >= 0);
    return 0;
}

static int run(const char *line)
{
    recorded = 0;
    fflush(stderr);
    dup2(devnull, 2); /* the shell's messages; fd 2 is libFuzzer's */
    int rc = sh_run_line(&session, line);
    fflush(stderr);
    dup2(fd2, 2);
    CHECK(rc == 0 || rc == 1);
    return rc;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char want[SH_MAXARGS + 1][4096];
    if (size > 6000)
        return 0;
    char *line = malloc(size + 1);
    if (!line)
        return 0;
    memcpy(line, data, size);
    line[size] = '\0';
    sh_session_init(&session);

    int n = expected(line, want);
    int rc = run(line);
    if (n > 0 && strcmp(want[0], "nosuch") != 0) {
        CHECK(rc == 0 && recorded && nwords == n);
        for (int i = 0; i < n; i++)
            CHECK(strcmp(words[i], want[i]) == 0);
        /* written back, each word quoted, the line parses the same */
        static char back[SH_MAXARGS * 4100];
        size_t m = 0;
        int quotable = 1;
        for (int i = 0; i < n && quotable; i++) {
            char q = strchr(want[i], '\'') ? '"' : '\'';
            quotable = !(strchr(want[i], '\'') && strchr(want[i], '"'));
            m += (size_t)snprintf(back + m, sizeof back - m, "%s%c%s%c",
                                  i ? " " : "", q, want[i], q);
        }
        if (quotable && m < 4096) {
            run(back);
            CHECK(recorded && nwords == n);
            for (int i = 0; i < n; i++)
                CHECK(strcmp(words[i], want[i]) == 0);
        }
    } else {
        CHECK(!recorded);
        CHECK(rc == (n == 0 ? 0 : 1));
    }
    sh_session_free(&session);
    free(line);
    return 0;
}
