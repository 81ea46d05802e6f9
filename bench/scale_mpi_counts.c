// Counts what a process asks of MPI, by the standard profiling interface (PMPI): each call
// grains' comm.cpp makes, its number, bytes sent and wall time inside it (waiting included).
// Preloaded into every rank by bench/scale.sh; as it exits each rank writes one line per call
// to $SCALE_MPI_COUNTS.RANK (call,count,bytes,seconds). Build:
//   mpicc -O2 -shared -fPIC -o build/scale/libscale_mpi_counts.so bench/scale_mpi_counts.c
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>

enum { ISEND, IRECV, WAITALL, ALLREDUCE, ALLGATHER, ALLGATHERV, ALLTOALL, BCAST, BARRIER, NCALLS };
static const char* names[NCALLS] = {"isend", "irecv", "waitall", "allreduce", "allgather", "allgatherv", "alltoall", "bcast", "barrier"};
static long long count[NCALLS], bytes[NCALLS];
static double secs[NCALLS];

static long long size_of(MPI_Datatype t, long long n) {
  int s = 0;
  PMPI_Type_size(t, &s);
  return n * s;
}
#define TIMED(k, nbytes, call)        \
  do {                                \
    double t0 = PMPI_Wtime();         \
    int rc = call;                    \
    secs[k] += PMPI_Wtime() - t0;     \
    ++count[k];                       \
    bytes[k] += (nbytes);             \
    return rc;                        \
  } while (0)

int MPI_Isend(const void* b, int n, MPI_Datatype t, int dest, int tag, MPI_Comm c, MPI_Request* r) {
  TIMED(ISEND, size_of(t, n), PMPI_Isend(b, n, t, dest, tag, c, r));
}
int MPI_Irecv(void* b, int n, MPI_Datatype t, int src, int tag, MPI_Comm c, MPI_Request* r) {
  TIMED(IRECV, 0, PMPI_Irecv(b, n, t, src, tag, c, r));
}
int MPI_Waitall(int n, MPI_Request* r, MPI_Status* s) { TIMED(WAITALL, 0, PMPI_Waitall(n, r, s)); }
int MPI_Allreduce(const void* sb, void* rb, int n, MPI_Datatype t, MPI_Op op, MPI_Comm c) {
  TIMED(ALLREDUCE, size_of(t, n), PMPI_Allreduce(sb, rb, n, t, op, c));
}
int MPI_Allgather(const void* sb, int sn, MPI_Datatype st, void* rb, int rn, MPI_Datatype rt, MPI_Comm c) {
  TIMED(ALLGATHER, size_of(st, sn), PMPI_Allgather(sb, sn, st, rb, rn, rt, c));
}
int MPI_Allgatherv(const void* sb, int sn, MPI_Datatype st, void* rb, const int* rn, const int* d, MPI_Datatype rt,
                   MPI_Comm c) {
  TIMED(ALLGATHERV, size_of(st, sn), PMPI_Allgatherv(sb, sn, st, rb, rn, d, rt, c));
}
int MPI_Alltoall(const void* sb, int sn, MPI_Datatype st, void* rb, int rn, MPI_Datatype rt, MPI_Comm c) {
  int p = 1;
  PMPI_Comm_size(c, &p);
  TIMED(ALLTOALL, size_of(st, (long long)sn * p), PMPI_Alltoall(sb, sn, st, rb, rn, rt, c));
}
int MPI_Bcast(void* b, int n, MPI_Datatype t, int root, MPI_Comm c) { TIMED(BCAST, size_of(t, n), PMPI_Bcast(b, n, t, root, c)); }
int MPI_Barrier(MPI_Comm c) { TIMED(BARRIER, 0, PMPI_Barrier(c)); }

// grains ends MPI by PMPI_Finalize (comm.cpp: a sequential MUMPS in the link defines a fake
// MPI_Finalize), so the lines are written as the process exits, the rank from the launcher.
__attribute__((destructor)) static void write_counts(void) {
  const char* base = getenv("SCALE_MPI_COUNTS");
  const char* rank = getenv("OMPI_COMM_WORLD_RANK");
  if (!base || !rank) return;
  char path[4096];
  snprintf(path, sizeof path, "%s.%s", base, rank);
  FILE* f = fopen(path, "w");
  if (!f) return;
  for (int k = 0; k < NCALLS; ++k) fprintf(f, "%s,%lld,%lld,%.6f\n", names[k], count[k], bytes[k], secs[k]);
  fclose(f);
}
