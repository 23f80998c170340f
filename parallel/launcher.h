// Whether this process was started by an MPI launcher (mpirun, mpiexec, srun), from the
// environment variables they set (Open MPI, MPICH / Hydra, PMIx). parallel::Session initialises
// MPI only then.
#pragma once

namespace uavarena::parallel {

bool started_by_launcher();

}  // namespace uavarena::parallel
