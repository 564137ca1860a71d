/* testutil: the tests' shared helpers (see testutil.h). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <cmocka.h>

#include "testutil.h"

int tu_run(char *out, size_t outlen, const char *fmt, ...)
{
    char cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    if (outlen)
        out[0] = '\0';
    fflush(NULL); /* the test's own lines come first in the log */
    FILE *p = popen(cmd, "r");
    if (!p)
        return -1;
    size_t n = 0;
    char drop[4096];
    for (;;) {
        size_t room = n + 1 < outlen ? outlen - 1 - n : 0;
        size_t got = room ? fread(out + n, 1, room, p) : fread(drop, 1, sizeof drop, p);
        if (!got)
            break;
        n += room ? got : 0;
    }
    if (outlen)
        out[n] = '\0';
    int st = pclose(p);
    return st != -1 && WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int tu_lines(const char *s)
{
    int n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

size_t tu_read_file(const char *path, char *buf, size_t len)
{
    FILE *f = fopen(path, "rb");
    size_t n = f && len ? fread(buf, 1, len - 1, f) : 0;
    if (len)
        buf[n] = '\0';
    if (f)
        fclose(f);
    return n;
}

int tu_same_file(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int same = fa && fb;
    while (same) {
        int ca = fgetc(fa), cb = fgetc(fb);
        if (ca != cb)
            same = 0;
        if (ca == EOF || cb == EOF)
            break;
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return same;
}

double tu_value_after(const char *text, const char *key)
{
    const char *p = strstr(text, key);
    if (!p) {
        print_error("'%s' not in output:\n%s\n", key, text);
        fail();
    }
    return strtod(p + strlen(key), NULL);
}
