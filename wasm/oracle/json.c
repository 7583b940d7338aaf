/* A minimal JSON reader: recursive descent into a JVal tree (json.h). */
#include "json.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  const char *s;
  size_t i;
  char *err;
  int errlen;
  int depth;
} P;

static int fail(P *p, const char *what) {
  if (p->err[0] == 0) snprintf(p->err, p->errlen, "%s at byte %zu", what, p->i);
  return 0;
}

static void ws(P *p) {
  while (p->s[p->i] == ' ' || p->s[p->i] == '\t' || p->s[p->i] == '\n' || p->s[p->i] == '\r') p->i++;
}

static int value(P *p, JVal *v);

static int string(P *p, char **out) {
  if (p->s[p->i] != '"') return fail(p, "expected a string");
  p->i++;
  size_t cap = 16, n = 0;
  char *b = malloc(cap);
  for (;;) {
    char c = p->s[p->i];
    if (c == 0) { free(b); return fail(p, "unterminated string"); }
    if ((unsigned char)c < 0x20) { free(b); return fail(p, "control character in a string"); }
    p->i++;
    if (c == '"') break;
    if (c == '\\') {
      char e = p->s[p->i++];
      switch (e) {
        case '"': case '\\': case '/': break;
        case 'b': e = '\b'; break;
        case 'f': e = '\f'; break;
        case 'n': e = '\n'; break;
        case 'r': e = '\r'; break;
        case 't': e = '\t'; break;
        case 'u': {
          /* keys and enum values are ASCII: anything else becomes '?' */
          unsigned code = 0;
          for (int k = 0; k < 4; k++) {
            char h = p->s[p->i++];
            code <<= 4;
            if (h >= '0' && h <= '9') code |= (unsigned)(h - '0');
            else if (h >= 'a' && h <= 'f') code |= (unsigned)(h - 'a' + 10);
            else if (h >= 'A' && h <= 'F') code |= (unsigned)(h - 'A' + 10);
            else { free(b); return fail(p, "bad \\u escape"); }
          }
          e = code < 0x80 ? (char)code : '?';
          break;
        }
        default: free(b); return fail(p, "bad escape in a string");
      }
      c = e;
    }
    if (n + 2 > cap) b = realloc(b, cap *= 2);
    b[n++] = c;
  }
  b[n] = 0;
  *out = b;
  return 1;
}

static int number(P *p, JVal *v) {
  const char *start = p->s + p->i;
  size_t j = p->i;
  /* JSON's grammar, checked before strtod (which would also take "inf", hex, ...) */
  if (p->s[j] == '-') j++;
  if (p->s[j] == '0') j++;
  else if (p->s[j] >= '1' && p->s[j] <= '9') while (p->s[j] >= '0' && p->s[j] <= '9') j++;
  else return fail(p, "unexpected character");
  if (p->s[j] == '.') {
    j++;
    if (!(p->s[j] >= '0' && p->s[j] <= '9')) return fail(p, "bad number");
    while (p->s[j] >= '0' && p->s[j] <= '9') j++;
  }
  if (p->s[j] == 'e' || p->s[j] == 'E') {
    j++;
    if (p->s[j] == '+' || p->s[j] == '-') j++;
    if (!(p->s[j] >= '0' && p->s[j] <= '9')) return fail(p, "bad number");
    while (p->s[j] >= '0' && p->s[j] <= '9') j++;
  }
  v->type = J_NUM;
  v->num = strtod(start, 0);
  p->i = j;
  return 1;
}

static int literal(P *p, const char *word, JType t, double num, JVal *v) {
  size_t n = strlen(word);
  if (strncmp(p->s + p->i, word, n) != 0) return fail(p, "unexpected character");
  p->i += n;
  v->type = t;
  v->num = num;
  return 1;
}

/* Items of an array or object, grown by doubling. */
static int container(P *p, JVal *v, int obj) {
  char close = obj ? '}' : ']';
  int cap = 0;
  v->type = obj ? J_OBJ : J_ARR;
  p->i++;
  ws(p);
  if (p->s[p->i] == close) { p->i++; return 1; }
  for (;;) {
    if (v->n == cap) {
      cap = cap ? cap * 2 : 8;
      v->items = realloc(v->items, sizeof(JVal) * cap);
      if (obj) v->keys = realloc(v->keys, sizeof(char *) * cap);
    }
    JVal *item = &v->items[v->n];
    memset(item, 0, sizeof *item);
    if (obj) {
      ws(p);
      char *key = 0;
      if (!string(p, &key)) return 0;
      v->keys[v->n] = key;
      ws(p);
      if (p->s[p->i] != ':') { v->n++; return fail(p, "expected ':'"); }
      p->i++;
    }
    v->n++;
    if (!value(p, item)) return 0;
    ws(p);
    if (p->s[p->i] == ',') { p->i++; continue; }
    if (p->s[p->i] == close) { p->i++; return 1; }
    return fail(p, obj ? "expected ',' or '}'" : "expected ',' or ']'");
  }
}

static int value(P *p, JVal *v) {
  ws(p);
  if (++p->depth > 64) return fail(p, "nested too deeply");
  int ok;
  switch (p->s[p->i]) {
    case '{': ok = container(p, v, 1); break;
    case '[': ok = container(p, v, 0); break;
    case '"': v->type = J_STR; ok = string(p, &v->str); break;
    case 't': ok = literal(p, "true", J_BOOL, 1, v); break;
    case 'f': ok = literal(p, "false", J_BOOL, 0, v); break;
    case 'n': ok = literal(p, "null", J_NULL, 0, v); break;
    case 0: ok = fail(p, "unexpected end of input"); break;
    default: ok = number(p, v);
  }
  p->depth--;
  return ok;
}

static void release(JVal *v) {
  for (int k = 0; k < v->n; k++) {
    release(&v->items[k]);
    if (v->type == J_OBJ) free(v->keys[k]);
  }
  free(v->items);
  free(v->keys);
  free(v->str);
}

JVal *json_parse(const char *text, char *err, int errlen) {
  P p = {text, 0, err, errlen, 0};
  err[0] = 0;
  JVal *v = calloc(1, sizeof *v);
  int ok = value(&p, v);
  if (ok) {
    ws(&p);
    if (text[p.i] != 0) ok = fail(&p, "unexpected text after the value");
  }
  if (!ok) {
    release(v);
    free(v);
    return 0;
  }
  return v;
}

void json_free(JVal *v) {
  if (!v) return;
  release(v);
  free(v);
}

const JVal *json_get(const JVal *obj, const char *key) {
  if (!obj || obj->type != J_OBJ) return 0;
  for (int k = 0; k < obj->n; k++)
    if (strcmp(obj->keys[k], key) == 0) return &obj->items[k];
  return 0;
}
