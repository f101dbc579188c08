/* sc_session_internal.h -- the session object, shared by the updater,
 * the brushes and the incremental shading.  Not public. */
#ifndef SC_SESSION_INTERNAL_H
#define SC_SESSION_INTERNAL_H

#include "sc_footprint.h"
#include "sc_fptable.h"
#include "sc_store_internal.h"
#include "splinecast_session.h"

/* One changed coefficient of a batch. */
typedef struct sc__change {
    int64_t index;  /* global C-order index */
    int32_t ijk[3];
    double before, after;
} sc__change;

/* One pixel's shading before a batch's incremental shading, kept so that
 * a cancelled or undone batch can put it back. */
typedef struct sc__shade_undo {
    int64_t p;
    double z, normal[3], shade;
} sc__shade_undo;

/* One view of the session: its image and how edits reach it. */
typedef struct sc__view {
    sc_store *store;   /* NULL: storeless (exact footprints) */
    sc_view_map map;   /* the store's view -> this view (identity if none) */
    int mirror;        /* columns mirrored by the map */
    sc_camera *cam;
    int32_t w, h;
    double *tau;       /* SC_UPDATE_TAU */
    double *T;         /* SC_UPDATE_MULTIPLICATIVE */
    int shared;        /* tau or T is borrowed (sc__session_share_value) */
    double *alpha;
    double *z, *normal, *shade; /* with shading */
    /* The batch journal (made on the first edit): pixels touched by the
     * current batch, each once (stamp == serial), with its value before
     * the batch, so that a failure can put every pixel back. */
    uint32_t *stamp;
    uint32_t serial;
    int64_t *touched;
    double *old_value;
    size_t ntouched;
    sc_rect dirty;
    sc_rect pending;   /* union of the batches' dirty rectangles since the
                          last sc_session_take_dirty */
    sc_rect pending_before; /* pending before the batch in hand */
    sc__shade_undo *undo; /* the batch's reshaded pixels, as they were */
    size_t nundo, undo_cap;
    const sc__page *held; /* the last page used, kept pinned between edits
                             (brushes and strokes stay in one brick) */
    /* The footprint table (orthographic views without pages: storeless,
     * or on a table store, whose table this borrows) gives the interior
     * coefficients' footprints; the boundary shell's are integrated
     * exactly in fp_cam's view (this view's camera, or the store's, whose
     * map then takes them here). */
    struct sc__fptable *table;
    int own_table;
    sc_camera *fp_cam;
    int own_fp_cam;
} sc__view;

#define SC__MAX_VIEWS 64

/* Progress of the batch in hand (sc_session_set_progress): units of work
 * done of total, reported into [base, base + share] of the call. */
typedef struct sc__batch_progress {
    double base, share, total, done, next; /* report when done reaches next */
    int cancelled;
} sc__batch_progress;

struct sc_session {
    sc_context *ctx;
    sc_volume *vol;    /* owns the current coefficients */
    sc_session_opts opts;
    int32_t n[3];
    int32_t lo[3], hi[3]; /* editable box: every view's, intersected */
    sc__view views[SC__MAX_VIEWS];
    int nviews;
    /* batch scratch */
    sc__change *changes;
    size_t changes_cap;
    sc_edit *edits;    /* brush -> edits */
    size_t edits_cap;
    sc__builder bd;    /* exact footprints */
    double *wrow;      /* one footprint's table weights (the largest view's) */
    size_t wrow_cap;
    sc_session_stats stats;
    sc__batch_progress bp;
    sc_progress_fn progress; /* of edits and brushes (sc_session_set_progress) */
    void *progress_user;
    /* where a batch's footprints and shading report in [0, 1]: base and
     * share of each (a scene's batch sets its patches' own) */
    double spans[4];
    struct sc__history *history; /* undo and redo (sc_history.c), NULL: off */
    struct sc__session_color *color; /* coloured images (sc_session_color.c), NULL: off */
};

/* Undo and redo (sc_history.c): record a batch just committed by
 * sc_session_edit (its journal and shading undo still in hand), or fail
 * (no memory: the caller then undoes the batch; the history is as it
 * was); forget every record (views were added: the records do not cover
 * them); free. */
typedef struct sc__history sc__history;
sc_status sc__history_record(sc_session *s, size_t nc);
void sc__history_clear(sc_session *s);
void sc__history_free(sc_session *s);

/* Colour (sc_session_color.c): after a committed batch, the cells'
 * bounds around its changes and (from_journal) the rays of the touched
 * pixels of every view; the rays of n pixels of view k whose int64
 * indices stand stride bytes apart (undo's records); the
 * planes of a view just added; free. */
typedef struct sc__session_color sc__session_color;
void sc__color_update(sc_session *s, const sc__change *ch, size_t nc, int from_journal);
void sc__color_update_pixels(sc_session *s, int k, const void *pixels, size_t stride, size_t n);
sc_status sc__color_add_view(sc_session *s, int k);
void sc__color_free(sc_session *s);

/* A batch of several sessions (a scene's patches) reports into one
 * progress: this session's footprints into [a0, a0 + as], its shading
 * into [s0, s0 + ss], with progress the batch's callback. */
void sc__session_batch_spans(sc_session *s, sc_progress_fn progress, void *user, double a0,
                             double as, double s0, double ss);

/* Start a phase of the batch: `total` units reported into [base, base +
 * share] of the progress. */
void sc__batch_phase(sc_session *s, double base, double share, double total);
int sc__batch_report(sc_session *s);
/* `units` more done; 0 when the progress callback cancelled the batch
 * (now or before).  Calls the callback about 64 times a phase. */
static inline int sc__batch_tick(sc_session *s, double units)
{
    s->bp.done += units;
    if (!s->progress || s->bp.done < s->bp.next)
        return !s->bp.cancelled;
    return sc__batch_report(s);
}

/* The steps of sc_session_edit, for callers whose batches span several
 * sessions (scenes of patches):
 *   prepare  checks a batch and reduces it to s->changes, *nc of them
 *            (nothing changes; errors name the element e as order[e],
 *            or e if order is NULL);
 *   apply    adds their footprints to every view, journalled; on failure
 *            the session's views are already put back.  alone = 0 when
 *            another session's apply may yet fail (keeps the journal of
 *            a one-coefficient batch, so that rollback can undo it);
 *   then commit (coefficients, shading, statistics) or rollback (every
 *   pixel back as before apply).  A commit that fails (out of memory, or
 *   cancelled while shading) has undone itself: rollback follows. */
sc_status sc__session_prepare(sc_session *s, const sc_edit *edits, size_t n, const size_t *order,
                              size_t *nc);
sc_status sc__session_apply(sc_session *s, size_t nc, int alone);
sc_status sc__session_commit(sc_session *s, size_t nc);
void sc__session_rollback(sc_session *s);
/* After a successful commit, while no other batch has begun: put the
 * coefficients and the shading back (then rollback puts the pixels back),
 * for a batch of several sessions of which a later one failed. */
void sc__session_uncommit(sc_session *s, size_t nc);

/* View 0 accumulates into buf (its own tau or T plane is freed; buf must
 * outlive the session): several sessions can add into one image.  buf
 * must already hold the image the view's would.  Its alpha plane is freed
 * too: the caller keeps the combined one. */
void sc__session_share_value(sc_session *s, double *buf);

/* Turn a brush into edits of the coefficients it reaches (s->edits);
 * *n gets their count.  Checks the brush. */
sc_status sc__brush_edits(sc_session *s, const sc_brush *b, size_t *n);
/* Changed from sc_brush_edits: the edits the brush became, valid until
 * the session's next call.  The scene layer reads sessions only through
 * these functions, never their fields. */
const sc_edit *sc__session_edits(const sc_session *s);

/* View `view`'s planes, read-only (tau or T by the mode; z, normal, shade
 * with shading, else NULL), and the rectangle the last batch changed. */
typedef struct sc__view_planes {
    const double *tau, *T, *alpha, *z, *normal, *shade;
    sc_rect dirty;
} sc__view_planes;
void sc__session_view_planes(const sc_session *s, int view, sc__view_planes *out);

/* Cast the touched rays of view v again for the iso-surface, after the
 * coefficients of `changes` were committed, keeping each changed pixel's
 * old shading in v->undo (room for v->ntouched made by the caller).
 * SC_CANCELLED (no message) when the batch's progress cancels it. */
sc_status sc__reshade(sc_session *s, sc__view *v, const sc__change *changes, size_t nchanges);

#endif
