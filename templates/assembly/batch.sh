#!/bin/bash
# clayflow assembly, {{kind}}: run this folder's deck unchanged under a batch scheduler.
# Slurm:  cd into this folder, then  sbatch batch.sh  (edit the #SBATCH lines: ranks, time);
# elsewhere (PBS, LSF, a workstation):  NP=4 bash batch.sh. What it runs is the command line
# the deck's header gives:  mpirun -np N lmp -in {{deck_name}} -var out OUT
# (ranks from SLURM_NTASKS, else NP, else 1; LAMMPS from LMP, else lmp on the PATH; the launcher
# from MPIRUN, e.g. MPIRUN=srun, else mpirun). Outputs go to OUT (default ../raw, the run
# folder's raw/); with checkpoints there and a resume deck here it resumes from the newest.
# Then, where clayflow is installed:  clayflow analyze <the run folder>
#SBATCH --job-name={{kind}}
#SBATCH --ntasks=4
#SBATCH --time=24:00:00
#SBATCH --output=slurm-%j.out
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-$(dirname "$0")}"
NP="${SLURM_NTASKS:-${NP:-1}}"
OUT="${OUT:-../raw}"
DECK={{deck_name}}
if [ -f {{resume_deck}} ] && compgen -G "$OUT/ckpt.*.restart" > /dev/null; then
    DECK={{resume_deck}}
fi
mkdir -p "$OUT"
exec ${MPIRUN:-mpirun} -np "$NP" "${LMP:-lmp}" -in "$DECK" -var deck . -var out "$OUT" \
    -log "$OUT/log.$(date +%Y%m%d-%H%M%S).lammps"
