/* testutil: the small helpers the C tests share (tests/render, tests/stat,
 * tests/store), one copy: run a program and keep what it printed, count
 * its lines, read a small file, compare two files, read a number after a
 * key, fail a test with a library's message at the caller's line.
 *
 * The static library `testutil` (tests/meson.build, testutil_dep); it needs
 * cmocka alone. Include it after <cmocka.h>.
 *
 *     int rc = tu_run(out, sizeof out, "%s %s 2>&1", prog, args);
 *     if (rc != 2 || tu_lines(out) != 1) fail_msg("exit %d: %s", rc, out);
 *     simfile *sf = simfile_open(path, err, sizeof err);
 *     TU_CHECK(sf, err);
 */
#ifndef TESTS_TESTUTIL_H
#define TESTS_TESTUTIL_H

#include <stddef.h>

/* Run the command (a printf format) through sh -c. out[outlen] receives the
 * first outlen - 1 bytes it writes to its standard output, NUL-terminated
 * (the rest is read and dropped: the program never blocks on a full pipe).
 * Its standard error goes where the command says: "PROG ARGS 2>&1" keeps
 * both, "PROG ARGS 2>&1 >FILE" the errors alone. Returns the exit status,
 * or -1 when the command died of a signal or could not be started. */
int tu_run(char *out, size_t outlen, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* The newlines in s. */
int tu_lines(const char *s);

/* The first len - 1 bytes of the file `path` into buf, NUL-terminated;
 * returns their count (0 and buf "" when the file cannot be read). */
size_t tu_read_file(const char *path, char *buf, size_t len);

/* 1 when the files a and b exist and hold the same bytes. */
int tu_same_file(const char *a, const char *b);

/* The number after the first `key` in text; fails the test, printing the
 * text, when key is not in it. */
double tu_value_after(const char *text, const char *key);

/* Fail the test unless `ok`, with the message `err` (a library's error
 * line), reported at the caller's file and line. */
#define TU_CHECK(ok, err)          \
    do {                           \
        if (!(ok))                 \
            fail_msg("%s", (err)); \
    } while (0)

#endif
