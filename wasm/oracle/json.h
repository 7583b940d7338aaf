/*
 * A minimal JSON reader for the oracle's input (the phenotype, docs/oracle.md):
 * the whole text parsed into a tree, numbers by strtod (so a JavaScript
 * number's shortest decimal form comes back to the same double), strings
 * without \u escapes beyond ASCII. No external library.
 */
#ifndef ORACLE_JSON_H
#define ORACLE_JSON_H

typedef enum { J_NULL, J_BOOL, J_NUM, J_STR, J_ARR, J_OBJ } JType;

typedef struct JVal {
  JType type;
  double num;          /* J_NUM, and J_BOOL as 0/1 */
  char *str;           /* J_STR */
  int n;               /* J_ARR, J_OBJ: number of items */
  struct JVal *items;  /* J_ARR, J_OBJ: the values */
  char **keys;         /* J_OBJ: the keys */
} JVal;

/* Parses text; on error returns 0 and writes a message (with the byte offset) to err. */
JVal *json_parse(const char *text, char *err, int errlen);
void json_free(JVal *v);
/* The member `key` of an object, or 0. */
const JVal *json_get(const JVal *obj, const char *key);

#endif
