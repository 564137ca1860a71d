/* calendar: the event calendar, an indexed binary heap holding one entry
 * (the earliest predicted event) per grain. Ties break on the grain index,
 * so the order of events, and the run, is reproducible bit for bit. */
#ifndef GS_CALENDAR_H
#define GS_CALENDAR_H
#include <stddef.h>

typedef struct cal cal;

cal *cal_create(size_t n);
void cal_destroy(cal *c);
/* Set grain i's event time and restore the heap order. */
void cal_set(cal *c, int i, double t);
double cal_time(const cal *c, int i);
/* Rebuild from scratch with grain i at time t[i] (after a relabelling). */
void cal_rebuild(cal *c, const double *t);
/* The grain with the earliest event. */
int cal_top(const cal *c);
double cal_top_time(const cal *c);
/* 0 if the heap property and index map hold. */
int cal_check(const cal *c);

#endif
