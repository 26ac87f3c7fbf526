/* huauv.fluid's attribute parsing, shared by hydro_config.c (values) and hydro_create.c
   (bodies, rotors, the instance). Internal to the plugin. */

#ifndef HUAUV_HYDRO_CONFIG_H
#define HUAUV_HYDRO_CONFIG_H

#include <setjmp.h>
#include <stddef.h>

#include "hydro.h"

typedef struct {
  const mjModel* m;
  int instance;
  char who[200];      /* "body 'name'" or "instance 'name'", for the messages */
  hydro_instance* h;  /* freed on error */
  jmp_buf fail;       /* where an error returns to, in hydro_create */
} hydro_ctx;

/* a warning "huauv.fluid: <who>, attribute '<key>': <why>", then back to hydro_create */
void hydro_fail(hydro_ctx* c, const char* key, const char* fmt, ...);
/* the attribute's text, or NULL where it is absent or empty */
const char* hydro_raw(hydro_ctx* c, const char* key);
/* up to max numbers from key into out (count in *n); 0 when the key is absent */
int hydro_numbers(hydro_ctx* c, const char* key, double* out, int max, int* n);
/* exactly n numbers (or one, repeated) >= lo (> lo if strict); dflt where absent; 1 if given */
int hydro_vec(hydro_ctx* c, const char* key, double* out, int n, const double* dflt, double lo,
              int strict);
double hydro_scalar(hydro_ctx* c, const char* key, double dflt, double lo, int strict);
/* the next token of s (separators: space, tab, comma, newline) into tok; NULL at the end */
const char* hydro_token(hydro_ctx* c, const char* key, const char* s, char* tok, size_t size);

int hydro_parse_terms(hydro_ctx* c);
void hydro_parse_env(hydro_ctx* c, hydro_env* e);
void hydro_parse_rotors(hydro_ctx* c, hydro_instance* h);
void hydro_parse_rotor_effects(hydro_ctx* c, hydro_instance* h);
const char* hydro_body_name(const mjModel* m, int b, char* buf, size_t size);

#endif
