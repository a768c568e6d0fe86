/* A CSV of numbers with a header row, for the C API's C99 clients: the
 * demo session and the CLI's output. Columns are found by name. Owns its
 * memory (free with csv_table_free). */
#ifndef DEIXIS_TESTS_CSV_TABLE_H
#define DEIXIS_TESTS_CSV_TABLE_H

#include <stddef.h>

#define CSV_TABLE_MAX_COLUMNS 128
#define CSV_TABLE_MAX_NAME 48

typedef struct csv_table {
  int column_count;
  char names[CSV_TABLE_MAX_COLUMNS][CSV_TABLE_MAX_NAME];
  size_t row_count;
  double* values; /* row-major, row_count x column_count */
} csv_table;

/* Reads `path`. On failure returns 0 and writes "path:line:column: problem"
 * into error (error_size bytes). */
int csv_table_read(const char* path, csv_table* table, char* error, size_t error_size);
/* Column index of `name`, or -1. */
int csv_table_column(const csv_table* table, const char* name);
double csv_table_at(const csv_table* table, size_t row, int column);
void csv_table_free(csv_table* table);

/* The whole file in a malloc'd buffer (caller frees); NULL on failure. */
unsigned char* read_whole_file(const char* path, size_t* size);

#endif
