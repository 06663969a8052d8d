/* checkpoint.c - checkpoint file: magic, version, fingerprint, state, arrays, checksum. */
#include "io/checkpoint.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io/io.h"

/* v2 adds each particle's spacing (particles.h l) after its depth; a v1 file is read with
 * every spacing the case's dx (all its runs had one size). */
static const char MAGIC[16] = "MPSFLOW-CKPT-v2";
static const char MAGIC_V1[16] = "MPSFLOW-CKPT-v1";

struct fingerprint {
	double d_over_dx, dx, dt, re_n, re_g, re_l, centre_x, centre_y, length, height;
	uint64_t capacity, n_col;
	int32_t x_boundary, y_boundary, wall_layers, pad;
};

/* The case that wrote a checkpoint is the reader's: the same integers, and reals equal to
 * 1e-12 relative (a radius rebuilt from its ratio to dx, remap.c, may differ in the last
 * bit). */
static int same_case(const struct fingerprint *a, const struct fingerprint *b)
{
	const double ra[] = {a->d_over_dx, a->dx, a->dt, a->re_n, a->re_g, a->re_l,
			     a->centre_x, a->centre_y, a->length, a->height};
	const double rb[] = {b->d_over_dx, b->dx, b->dt, b->re_n, b->re_g, b->re_l,
			     b->centre_x, b->centre_y, b->length, b->height};
	for (size_t k = 0; k < sizeof ra / sizeof ra[0]; k++)
		if (!(fabs(ra[k] - rb[k]) <= 1e-12 * fabs(rb[k])))
			return 0;
	return a->capacity == b->capacity && a->n_col == b->n_col &&
	       a->x_boundary == b->x_boundary && a->y_boundary == b->y_boundary &&
	       a->wall_layers == b->wall_layers;
}

struct state {
	int64_t step, next_id, escapes_total, collisions_total, refills_total, count, n_snap;
	double piston_front, piston_s;
	int32_t ppe_bad_streak, pad;
};

static void fingerprint_of(const struct sim *s, struct fingerprint *f)
{
	memset(f, 0, sizeof *f);
	const struct config *c = &s->dom.cfg;
	f->d_over_dx = c->d_over_dx, f->dx = s->dom.geo.dx, f->dt = s->dom.dt;
	f->re_n = s->dom.re_n, f->re_g = s->dom.re_g, f->re_l = s->dom.re_l;
	f->centre_x = c->centre_x, f->centre_y = c->centre_y;
	f->length = c->length, f->height = c->height;
	f->capacity = s->p->capacity, f->n_col = s->dom.geo.n_col;
	f->x_boundary = (int32_t)c->x_boundary, f->y_boundary = (int32_t)c->y_boundary;
	f->wall_layers = c->wall_layers;
}

struct writer {
	FILE *f;
	uint64_t hash;
	int ok;
	int err; /* errno of the first failed write */
};

static void put(struct writer *w, const void *data, size_t n)
{
	const unsigned char *b = data;
	for (size_t i = 0; i < n; i++)
		w->hash = (w->hash ^ b[i]) * 1099511628211ull;
	if (w->ok && n && fwrite(data, 1, n, w->f) != n) {
		w->ok = 0;
		w->err = errno;
	}
}

static int get(FILE *f, uint64_t *hash, void *data, size_t n)
{
	if (n && fread(data, 1, n, f) != n)
		return 0;
	const unsigned char *b = data;
	for (size_t i = 0; i < n; i++)
		*hash = (*hash ^ b[i]) * 1099511628211ull;
	return 1;
}

enum mps_status checkpoint_write(const char *path, const struct sim *s, const int64_t *snap_steps,
				 size_t n_snap, const void *extra, size_t extra_len,
				 struct report *r)
{
	char tmp[4200];
	snprintf(tmp, sizeof tmp, "%s.tmp", path);
	struct writer w = {fopen(tmp, "wb"), 1469598103934665603ull, 1, 0};
	if (!w.f)
		return report_fail(r, MPS_ERR_SYSTEM, "%s: cannot write checkpoint: %s", tmp,
				   strerror(errno));
	const struct particles *p = s->p;
	struct fingerprint fp;
	fingerprint_of(s, &fp);
	const struct counters *ctr = &s->counters;
	struct state st = {ctr->step, ctr->next_id, ctr->escapes_total, ctr->collisions_total,
			   ctr->refills_total, (int64_t)p->count, (int64_t)n_snap, ctr->piston_front,
			   ctr->piston_s, ctr->ppe_bad_streak, 0};
	put(&w, MAGIC, sizeof MAGIC);
	put(&w, &fp, sizeof fp);
	put(&w, &st, sizeof st);
	const double *reals[] = {p->x, p->y, p->u, p->v, p->p, p->n, p->nx, p->ny, p->depth, p->l};
	for (size_t k = 0; k < sizeof reals / sizeof reals[0]; k++)
		put(&w, reals[k], p->count * sizeof(double));
	put(&w, p->id, p->count * sizeof(int64_t));
	put(&w, p->type, p->count);
	put(&w, p->wall, p->count);
	put(&w, p->out, p->count);
	put(&w, snap_steps, n_snap * sizeof(int64_t));
	uint64_t elen = extra_len;
	put(&w, &elen, sizeof elen);
	put(&w, extra, extra_len);
	uint64_t h = w.hash;
	put(&w, &h, sizeof h);
	if (fclose(w.f) != 0 && w.ok) {
		w.ok = 0;
		w.err = errno;
	}
	if (!w.ok) {
		remove(tmp);
		return report_fail(r, MPS_ERR_SYSTEM, "%s: write failed: %s", tmp, strerror(w.err));
	}
	return io_commit_file(tmp, path, r);
}

/* Magic, fingerprint and state, hashed into *h; *version 1 or 2; a message naming path on
 * failure. */
static int read_header(FILE *f, uint64_t *h, const char *path, struct fingerprint *fp,
		       struct state *st, int *version, struct report *r)
{
	char magic[16];
	int ok = get(f, h, magic, sizeof magic);
	*version = ok && !memcmp(magic, MAGIC, sizeof magic)      ? 2
		   : ok && !memcmp(magic, MAGIC_V1, sizeof magic) ? 1
								  : 0;
	if (!*version) {
		report_fail(r, MPS_ERR_INPUT, "%s: not an mpsflow checkpoint (bad magic)", path);
		return 0;
	}
	if (!get(f, h, fp, sizeof *fp) || !get(f, h, st, sizeof *st)) {
		report_fail(r, MPS_ERR_INPUT, "%s: truncated checkpoint", path);
		return 0;
	}
	return 1;
}

/* Bytes from the position of f to its end (0 when unknown). */
static uint64_t remaining(FILE *f)
{
	long here = ftell(f);
	if (here < 0 || fseek(f, 0, SEEK_END) != 0)
		return 0;
	long end = ftell(f);
	if (fseek(f, here, SEEK_SET) != 0 || end < here)
		return 0;
	return (uint64_t)(end - here);
}

/* NULL when the state read is one the solver can index by and compute with: particle
 * types, wall kinds and band flags in range, finite positions (and fluid fields), counts
 * that are not negative, snapshot steps ascending up to the checkpoint's step; otherwise
 * what is wrong. */
static const char *valid_state(const struct particles *p, const int64_t *snaps, size_t n_snap,
			       const struct state *st)
{
	if (st->step < 0 || st->next_id < 0 || st->escapes_total < 0 ||
	    st->collisions_total < 0 || st->refills_total < 0 || st->ppe_bad_streak < 0)
		return "a negative step or counter";
	if (!isfinite(st->piston_front) || !isfinite(st->piston_s))
		return "piston position not finite";
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] > MPS_GHOST || p->wall[i] > MPS_WALL_BODY || p->out[i] > 1)
			return "particle type, wall kind or band flag out of range";
		/* positions and wall geometry of every slot; the fluid's fields, which every
		 * step of the run that wrote it checked (sim.c, Step 13) */
		const int fluid = p->type[i] == MPS_FLUID;
		const double v[] = {p->x[i], p->y[i], p->nx[i], p->ny[i], p->depth[i],
				    fluid ? p->u[i] : 0.0, fluid ? p->v[i] : 0.0,
				    fluid ? p->p[i] : 0.0, fluid ? p->n[i] : 0.0};
		for (size_t k = 0; k < sizeof v / sizeof v[0]; k++)
			if (!isfinite(v[k]))
				return "a particle value not finite";
	}
	for (size_t k = 0; k < n_snap; k++)
		if (snaps[k] < 0 || snaps[k] > st->step || (k && snaps[k] <= snaps[k - 1]))
			return "snapshot steps not ascending up to the checkpoint's step";
	return NULL;
}

enum mps_status checkpoint_read(const char *path, struct sim *s, int64_t **snap_steps,
				size_t *n_snap, void *extra, size_t extra_len, struct report *r)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return report_fail(r, MPS_ERR_INPUT, "%s: cannot open checkpoint: %s", path,
				   strerror(errno));
	uint64_t h = 1469598103934665603ull;
	struct fingerprint fp, mine;
	struct state st;
	enum mps_status rc = MPS_ERR_INPUT;
	int64_t *snaps = NULL;
	int version = 0;
	if (!read_header(f, &h, path, &fp, &st, &version, r))
		goto done;
	fingerprint_of(s, &mine);
	if (!same_case(&fp, &mine)) {
		report_fail(r, MPS_ERR_INPUT,
			    "%s: checkpoint does not match the case: it was written for D/dx = %g, "
			    "dt = %.9g s, capacity %llu, domain %g x %g m; the case gives D/dx = %g, "
			    "dt = %.9g s, capacity %llu, domain %g x %g m (geometry, radii and dt "
			    "must be the same)",
			path, fp.d_over_dx, fp.dt, (unsigned long long)fp.capacity, fp.length,
			fp.height, mine.d_over_dx, mine.dt, (unsigned long long)mine.capacity,
			mine.length, mine.height);
		goto done;
	}
	struct particles *p = s->p;
	if (st.count < 0 || (uint64_t)st.count > p->capacity || st.n_snap < 0) {
		report_fail(r, MPS_ERR_INPUT, "%s: corrupt checkpoint (count)", path);
		goto done;
	}
	/* the snapshot list cannot be longer than what is left of the file */
	if ((uint64_t)st.n_snap > remaining(f) / sizeof(int64_t)) {
		report_fail(r, MPS_ERR_INPUT, "%s: truncated or damaged checkpoint (a list of %lld "
			    "snapshots in a file of %lld bytes)", path, (long long)st.n_snap,
			    (long long)remaining(f));
		goto done;
	}
	p->count = (size_t)st.count;
	double *reals[] = {p->x, p->y, p->u, p->v, p->p, p->n, p->nx, p->ny, p->depth, p->l};
	const size_t n_reals = sizeof reals / sizeof reals[0] - (version == 1);
	int ok = 1;
	for (size_t k = 0; k < n_reals; k++)
		ok = ok && get(f, &h, reals[k], p->count * sizeof(double));
	if (version == 1)
		for (size_t i = 0; i < p->count; i++)
			p->l[i] = s->dom.geo.dx;
	ok = ok && get(f, &h, p->id, p->count * sizeof(int64_t));
	ok = ok && get(f, &h, p->type, p->count) && get(f, &h, p->wall, p->count) &&
	     get(f, &h, p->out, p->count);
	snaps = malloc(((size_t)st.n_snap + 1) * sizeof(int64_t));
	ok = ok && snaps && get(f, &h, snaps, (size_t)st.n_snap * sizeof(int64_t));
	uint64_t elen = 0;
	ok = ok && get(f, &h, &elen, sizeof elen);
	if (ok && !extra) { /* skipped, but still part of the checksum */
		unsigned char buf[4096];
		for (uint64_t left = elen; ok && left > 0;) {
			size_t n = left < sizeof buf ? (size_t)left : sizeof buf;
			ok = get(f, &h, buf, n);
			left -= n;
		}
		extra_len = (size_t)elen;
	}
	if (ok && elen != extra_len) {
		report_fail(r, MPS_ERR_INPUT,
			    "%s: checkpoint holds %llu bytes of time means, the case needs %zu "
			    "(the means grid or body changed)",
			path, (unsigned long long)elen, extra_len);
		goto done;
	}
	if (extra)
		ok = ok && get(f, &h, extra, extra_len);
	uint64_t expect = h, stored = 0;
	ok = ok && fread(&stored, sizeof stored, 1, f) == 1;
	if (!ok || stored != expect) {
		report_fail(r, MPS_ERR_INPUT, "%s: truncated or damaged checkpoint (checksum)", path);
		goto done;
	}
	if (fgetc(f) != EOF) {
		report_fail(r, MPS_ERR_INPUT, "%s: damaged checkpoint (bytes after its checksum)",
			    path);
		goto done;
	}
	/* what the checksum cannot vouch for: a file written by other means */
	const char *bad = valid_state(p, snaps, (size_t)st.n_snap, &st);
	if (bad) {
		report_fail(r, MPS_ERR_INPUT, "%s: corrupt checkpoint (%s)", path, bad);
		goto done;
	}
	struct counters *ctr = &s->counters;
	ctr->step = st.step, ctr->next_id = st.next_id;
	ctr->escapes_total = st.escapes_total, ctr->collisions_total = st.collisions_total;
	ctr->refills_total = st.refills_total;
	ctr->piston_front = st.piston_front, ctr->piston_s = st.piston_s;
	ctr->ppe_bad_streak = st.ppe_bad_streak;
	*snap_steps = snaps, *n_snap = (size_t)st.n_snap;
	snaps = NULL;
	rc = MPS_OK;
done:
	free(snaps);
	fclose(f);
	return rc;
}

enum mps_status checkpoint_peek(const char *path, struct checkpoint_info *info,
				struct report *r)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return report_fail(r, MPS_ERR_INPUT, "%s: cannot open checkpoint: %s", path,
				   strerror(errno));
	uint64_t h = 0;
	struct fingerprint fp;
	struct state st;
	enum mps_status rc = MPS_ERR_INPUT;
	int version = 0;
	if (read_header(f, &h, path, &fp, &st, &version, r)) {
		if (!(fp.d_over_dx >= 2) || !(fp.dt > 0) || st.step < 0) {
			report_fail(r, MPS_ERR_INPUT, "%s: corrupt checkpoint (D/dx %g, dt %g s, "
				    "step %lld)", path, fp.d_over_dx, fp.dt, (long long)st.step);
		} else {
			*info = (struct checkpoint_info){
				.d_over_dx = fp.d_over_dx, .dt = fp.dt, .time = (double)st.step * fp.dt,
				.re_n_over_dx = fp.re_n / fp.dx, .re_g_over_dx = fp.re_g / fp.dx,
				.re_l_over_dx = fp.re_l / fp.dx, .wall_layers = fp.wall_layers};
			rc = MPS_OK;
		}
	}
	fclose(f);
	return rc;
}
