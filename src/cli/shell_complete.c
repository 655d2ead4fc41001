/* shell_complete.c: TAB completion for `stickslip shell` (GNU readline):
 * command names first; then, by command, parameter and setting names,
 * model, rule and plot words, `to`, labels after from, orbit, curve and
 * plot orbit, and file names for save, load, params and plot ... to. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <readline/readline.h>
#include "shell.h"

/* The candidates of the word being completed: up to four NULL-terminated
 * lists, walked by the generator. */
static const char *const *lists[4];
static int nlists;

static const char *const show_words[] = {"model", "rule", "ic", NULL};
static const char *const to_word[] = {"to", NULL};
static const char *const branch_words[] = {
    "period", "stick_duration", "max_theta_dot", "max_abs_multiplier", NULL};

static const char *param_words[SS_NPARAMS + 1];
static const char *command_words[64];

/* The session's labels as words ("1", "2", ...), rebuilt at each TAB:
 * after from, orbit and curve. */
static const sh_session *session;
#define LABEL_WORDS_MAX 4096
static char label_text[LABEL_WORDS_MAX][12];
static const char *label_words[LABEL_WORDS_MAX + 1];

static const char *const *labels_now(void)
{
    size_t n = 0;
    for (size_t i = 0; session && i < session->nlabels
                       && n < LABEL_WORDS_MAX; i++, n++) {
        snprintf(label_text[n], sizeof label_text[n], "%d",
                 session->labels[i].lab);
        label_words[n] = label_text[n];
    }
    label_words[n] = NULL;
    return label_words;
}

static char *generator(const char *text, int state)
{
    static int li, wi;
    static size_t len;
    if (!state) {
        li = 0;
        wi = 0;
        len = strlen(text);
    }
    for (; li < nlists; li++, wi = 0)
        while (lists[li][wi]) {
            const char *w = lists[li][wi++];
            if (strncmp(w, text, len) == 0)
                return strdup(w);
        }
    return NULL;
}

/* Words of the line before the one being completed. */
static int words_before(int start, char words[][32], int max)
{
    int n = 0, i = 0;
    while (i < start && n < max) {
        while (i < start && (rl_line_buffer[i] == ' '
                             || rl_line_buffer[i] == '\t'))
            i++;
        if (i >= start)
            break;
        int j = 0;
        while (i < start && rl_line_buffer[i] != ' '
               && rl_line_buffer[i] != '\t') {
            if (j < 31)
                words[n][j++] = rl_line_buffer[i];
            i++;
        }
        words[n++][j] = '\0';
    }
    return n;
}

static char **complete(const char *text, int start, int end)
{
    (void)end;
    char w[8][32];
    int n = words_before(start, w, 8);
    nlists = 0;
    rl_attempted_completion_over = 1; /* no file names unless asked */
    if (n == 0)
        lists[nlists++] = command_words;
    else {
        const char *c = w[0];
        if (strcmp(c, "set") == 0 && n == 1) {
            lists[nlists++] = param_words;
            lists[nlists++] = sh_setting_names;
        } else if (strcmp(c, "show") == 0) {
            lists[nlists++] = param_words;
            lists[nlists++] = sh_setting_names;
            lists[nlists++] = show_words;
        } else if (strcmp(c, "model") == 0 && n == 1)
            lists[nlists++] = sh_model_words;
        else if (strcmp(c, "rule") == 0 && n == 1)
            lists[nlists++] = sh_rule_words;
        else if (strcmp(c, "continue") == 0 && n == 1)
            lists[nlists++] = param_words;
        else if (strcmp(c, "from") == 0 && n == 2)
            lists[nlists++] = param_words;
        else if ((strcmp(c, "from") == 0 || strcmp(c, "orbit") == 0
                  || strcmp(c, "curve") == 0) && n == 1)
            lists[nlists++] = labels_now();
        else if (strcmp(c, "curve") == 0 && n == 2)
            lists[nlists++] = param_words;
        else if (strcmp(c, "plot") == 0 && n == 2 && strcmp(w[1], "orbit") == 0)
            lists[nlists++] = labels_now(), lists[nlists++] = to_word;
        else if (strcmp(c, "help") == 0 && n == 1)
            lists[nlists++] = command_words;
        else if (strcmp(c, "plot") == 0) {
            if (n == 1)
                lists[nlists++] = sh_plot_words;
            else if (strcmp(w[n - 1], "to") == 0) {
                rl_attempted_completion_over = 0;
                return NULL; /* readline's file names */
            } else {
                if (strcmp(w[1], "branch") == 0)
                    lists[nlists++] = branch_words;
                lists[nlists++] = to_word;
            }
        } else if ((strcmp(c, "save") == 0 || strcmp(c, "load") == 0
                    || strcmp(c, "params") == 0) && n == 1) {
            rl_attempted_completion_over = 0;
            return NULL;
        }
    }
    if (nlists == 0)
        return NULL;
    return rl_completion_matches(text, generator);
}

void sh_complete_init(const sh_session *s)
{
    session = s;
    for (int i = 0; i < SS_NPARAMS; i++)
        param_words[i] = ss_param_name(i);
    param_words[SS_NPARAMS] = NULL;
    size_t n = 0;
    for (; n < sh_ncommands && n + 1 < sizeof command_words
                                           / sizeof command_words[0]; n++)
        command_words[n] = sh_commands[n].name;
    command_words[n] = NULL;
    rl_attempted_completion_function = complete;
    /* a second TAB lists the candidates once the common prefix is in
     * (kapp TAB: kappa_, TAB: kappa_p kappa_i); ~/.inputrc may say no */
    rl_variable_bind("show-all-if-unmodified", "on");
}
