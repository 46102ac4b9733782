# OpenFOAM environment (sourced). "build": wmake against the source tree's headers;
# "run": Debian's binaries and libraries. Needs common.sh's FOAM_ROOT.
case "${1:-run}" in
  build) export WM_PROJECT_DIR=$FOAM_ROOT/OpenFOAM-v1912 ;;
  run)   export WM_PROJECT_DIR=/usr/share/openfoam ;;
esac
export WM_PROJECT=OpenFOAM WM_PROJECT_VERSION=v1912 WM_ARCH=linux64 WM_COMPILER=Gcc \
  WM_COMPILER_TYPE=system WM_PRECISION_OPTION=DP WM_LABEL_SIZE=32 WM_COMPILE_OPTION=Opt \
  WM_OPTIONS=linux64GccDPInt32Opt WM_MPLIB=SYSTEMOPENMPI WM_OSTYPE=POSIX
export WM_DIR=$WM_PROJECT_DIR/wmake
export FOAM_LIBBIN=/usr/lib
[ "${1:-run}" = build ] && export PATH=$WM_DIR:$PATH
# MPI as root on a 2-core machine (SPEC.md §4)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
true
