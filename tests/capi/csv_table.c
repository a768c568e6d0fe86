#include "csv_table.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

unsigned char* read_whole_file(const char* path, size_t* size) {
  FILE* f = fopen(path, "rb");
  unsigned char* data = NULL;
  size_t used = 0, capacity = 0;
  if (!f) return NULL;
  for (;;) {
    size_t got;
    if (used == capacity) {
      unsigned char* grown;
      capacity = capacity ? 2 * capacity : 65536;
      grown = (unsigned char*)realloc(data, capacity + 1);
      if (!grown) {
        free(data);
        fclose(f);
        return NULL;
      }
      data = grown;
    }
    got = fread(data + used, 1, capacity - used, f);
    used += got;
    if (got == 0) break;
  }
  if (ferror(f)) {
    free(data);
    fclose(f);
    return NULL;
  }
  fclose(f);
  data[used] = '\0'; /* room was kept: the text parser relies on it */
  *size = used;
  return data;
}

/* One field [begin, end) of `line` as a finite number. */
static int parse_number(const char* begin, const char* end, double* out) {
  char buf[64];
  char* stop = NULL;
  size_t n = (size_t)(end - begin);
  if (n == 0 || n >= sizeof buf) return 0;
  memcpy(buf, begin, n);
  buf[n] = '\0';
  errno = 0;
  *out = strtod(buf, &stop);
  return errno == 0 && stop == buf + n && isfinite(*out);
}

int csv_table_read(const char* path, csv_table* table, char* error, size_t error_size) {
  size_t size = 0, capacity = 0, line_no = 0;
  unsigned char* text = read_whole_file(path, &size);
  const char* p;
  const char* text_end;
  memset(table, 0, sizeof *table);
  if (!text) {
    snprintf(error, error_size, "%s: cannot read the file", path);
    return 0;
  }
  p = (const char*)text;
  text_end = p + size;
  while (p < text_end) {
    const char* line_end = memchr(p, '\n', (size_t)(text_end - p));
    const char* field = p;
    int column = 0;
    if (!line_end) line_end = text_end;
    ++line_no;
    if (line_end > p && line_end[-1] == '\r') --line_end;
    if (line_end == p) { /* blank line: only allowed at the end */
      p = line_end + 1;
      continue;
    }
    if (line_no > 1 && table->row_count == capacity) {
      double* grown;
      capacity = capacity ? 2 * capacity : 1024;
      grown = (double*)realloc(table->values, capacity * (size_t)table->column_count * sizeof(double));
      if (!grown) {
        snprintf(error, error_size, "%s:%lu: out of memory", path, (unsigned long)line_no);
        goto fail;
      }
      table->values = grown;
    }
    for (;;) {
      const char* comma = memchr(field, ',', (size_t)(line_end - field));
      const char* field_end = comma ? comma : line_end;
      if (column >= CSV_TABLE_MAX_COLUMNS || (line_no > 1 && column >= table->column_count)) {
        snprintf(error, error_size, "%s:%lu:%d: more fields than the header's %d", path, (unsigned long)line_no,
                 column + 1, table->column_count);
        goto fail;
      }
      if (line_no == 1) {
        size_t n = (size_t)(field_end - field);
        if (n == 0 || n >= CSV_TABLE_MAX_NAME) {
          snprintf(error, error_size, "%s:1:%d: empty or too long column name", path, column + 1);
          goto fail;
        }
        memcpy(table->names[column], field, n);
        table->names[column][n] = '\0';
      } else if (!parse_number(field, field_end,
                               &table->values[table->row_count * (size_t)table->column_count + (size_t)column])) {
        snprintf(error, error_size, "%s:%lu:%d (%s): not a finite number", path, (unsigned long)line_no, column + 1,
                 table->names[column]);
        goto fail;
      }
      ++column;
      if (!comma) break;
      field = comma + 1;
    }
    if (line_no == 1) {
      table->column_count = column;
    } else if (column != table->column_count) {
      snprintf(error, error_size, "%s:%lu: %d fields, the header has %d", path, (unsigned long)line_no, column,
               table->column_count);
      goto fail;
    } else {
      ++table->row_count;
    }
    p = line_end < text_end && *line_end == '\r' ? line_end + 2 : line_end + 1;
  }
  free(text);
  if (table->column_count == 0) {
    snprintf(error, error_size, "%s: no header row", path);
    csv_table_free(table);
    return 0;
  }
  return 1;
fail:
  free(text);
  csv_table_free(table);
  return 0;
}

int csv_table_column(const csv_table* table, const char* name) {
  int c;
  for (c = 0; c < table->column_count; ++c)
    if (strcmp(table->names[c], name) == 0) return c;
  return -1;
}

double csv_table_at(const csv_table* table, size_t row, int column) {
  return table->values[row * (size_t)table->column_count + (size_t)column];
}

void csv_table_free(csv_table* table) {
  free(table->values);
  table->values = NULL;
  table->row_count = 0;
  table->column_count = 0;
}
