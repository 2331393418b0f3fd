/* mpi.h: sweeps and images over several processes with MPI (Message Passing
 * Interface Forum, "MPI: A Message-Passing Interface Standard", version 3.1,
 * 2015), started by mpirun or srun (bench/harness/mpi.c).
 *
 * Rank 0 runs the command: it owns the work list, the journal and every
 * output file. The other ranks are workers that wait in mc_mpi_serve for what
 * rank 0 sends: the cells of a sweep, handed out one at a time and largest
 * first, whose rows come back as CSV lines (%.17g, read back bit for bit), or
 * the tiles of an image, dealt round-robin, whose per-pixel numbers come back
 * whole. Cells and pixels depend on their own keys alone, so the outputs are
 * the bytes of a one-process run.
 *
 * MPI is started only under a launcher (mpirun's or PMIx's variables in the
 * environment); otherwise, and in a build without MC_HAVE_MPI, where every
 * function below is a stub, there is one rank and nothing changes. */
#ifndef MC_MPI_H
#define MC_MPI_H

#include <stddef.h>
#include <stdint.h>

#include "bench/harness/image.h"
#include "core/error.h"
#include "estimators/estimator.h"
#include "integrands/integrand.h"
#include "reports/row.h"

/* One cell of a sweep: indices into the job's integrands and estimators. */
typedef struct mc_mpi_cell {
    size_t integrand, estimator;
    uint64_t n;
    const mc_plan *plan; /* rank 0's binding of the pair */
} mc_mpi_cell;

/* A sweep as rank 0 built it: the specs (sent to the workers, which build
 * their own) and rank 0's integrands and estimators built from them. */
typedef struct mc_mpi_sweep {
    const char *const *integrand_specs;
    mc_integrand *const *integrands;
    size_t n_integrands;
    const char *const *estimator_specs;
    mc_estimator *const *estimators;
    size_t n_estimators;
    uint64_t replicates, seed;
    int threads;
    const char *command; /* "mcvar sweep", the prefix of a failure's message */
} mc_mpi_sweep;

/* A finished cell (cells[cell]) on rank 0's main thread, in the order cells
 * finish; the callee takes row. */
typedef void (*mc_mpi_row_fn)(void *ctx, size_t cell, mc_row *row);

#ifdef MC_HAVE_MPI

/* Start MPI when a launcher started this process; returns the rank. */
int mc_mpi_start(int *argc, char ***argv);
int mc_mpi_rank(void);
int mc_mpi_size(void);
/* A worker's life: run what rank 0 sends until it says stop; returns the
 * exit code. */
int mc_mpi_serve(void);
/* Rank 0, when its command returns status: release the workers and end MPI
 * (an abort of every rank when some are still working). Returns status. */
int mc_mpi_stop(int status);

/* Rank 0: run cells[count] on every rank, rank 0's own share on a second
 * thread beside the dispatch; largest first (n x M x dim). Returns when all
 * have called on_row; a failure on any rank is printed as
 * "COMMAND: rank R, cell ...: what" and ends the run with exit 3. On stderr, a
 * line with the ranks' shares and rank 0's dispatch CPU time per cell. */
void mc_mpi_run_cells(const mc_mpi_sweep *job, const mc_mpi_cell *cells, size_t count,
                      mc_mpi_row_fn on_row, void *ctx);

/* Images (bench/harness/image.c): rank 0 sends opt to the workers before its
 * own tiles; tile t is rendered by rank mc_mpi_tile_owner(t); then
 * mc_mpi_gather_image brings the workers' pixels, counters and CPU time into
 * rank 0's r, or sends a worker's own. */
void mc_mpi_render_begin(const mc_render_options *opt);
int mc_mpi_tile_owner(long long tile);
mc_status mc_mpi_gather_image(mc_render_result *r, int tile, mc_counters *counters, double *cpu,
                              mc_error *err);

#else

static inline int mc_mpi_start(int *argc, char ***argv) { (void)argc, (void)argv; return 0; }
static inline int mc_mpi_rank(void) { return 0; }
static inline int mc_mpi_size(void) { return 1; }
static inline int mc_mpi_serve(void) { return 0; }
static inline int mc_mpi_stop(int status) { return status; }
static inline void mc_mpi_run_cells(const mc_mpi_sweep *job, const mc_mpi_cell *cells,
                                    size_t count, mc_mpi_row_fn on_row, void *ctx)
{
    (void)job, (void)cells, (void)count, (void)on_row, (void)ctx;
}
static inline void mc_mpi_render_begin(const mc_render_options *opt) { (void)opt; }
static inline int mc_mpi_tile_owner(long long tile) { (void)tile; return 0; }
static inline mc_status mc_mpi_gather_image(mc_render_result *r, int tile,
                                            mc_counters *counters, double *cpu, mc_error *err)
{
    (void)r, (void)tile, (void)counters, (void)cpu, (void)err;
    return MC_OK;
}

#endif

#endif
