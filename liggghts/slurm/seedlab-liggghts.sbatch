#!/bin/bash
# SLURM batch template: run a seedlab rig on LIGGGHTS across nodes.
#   sbatch liggghts/slurm/seedlab-liggghts.sbatch            (edit the #SBATCH lines and RIG_ARGS first)
# seedlab itself runs on the first node: it writes the case, starts mpirun for LIGGGHTS (which
# takes the allocation from SLURM: OpenMPI's mpirun reads SLURM_* and needs no hostfile), then
# reads the dumps and applies the rig's instrument. Use a shared file system for --out.
#SBATCH --job-name=seedlab-liggghts
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=16
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=seedlab-liggghts-%j.out

set -euo pipefail
SEEDLAB=${SEEDLAB:-seedlab}                 # path to the seedlab executable
OUT=${OUT:-runs/liggghts-$SLURM_JOB_ID}     # on a shared file system
RIG_ARGS=${RIG_ARGS:-"drop_tower --seed soybean --reps 5"}
NP=${SLURM_NTASKS:-1}

# OpenMPI inside SLURM: bind one rank per core; add site options here (fabric, btl/pml).
MPI_ARGS=${MPI_ARGS:-"--bind-to core --map-by core"}

# shellcheck disable=SC2086
"$SEEDLAB" run $RIG_ARGS --engine liggghts --np "$NP" --mpi-args "$MPI_ARGS" --out "$OUT" --no-video
