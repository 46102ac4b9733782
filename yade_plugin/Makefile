# Builds libscaledem.so, our YADE plugin, against a YADE build tree.
# Called by toolchain/build_plugin.sh with YADE_BUILD, YADE_LIBDIR and OUT set.
# The compile flags are YADE's own (from its pkg_dem target), so ABI and defines match.
# Sources are named relative to this folder, so ccache reuses the objects of unchanged files
# across checkouts (work tree, CI clone) and a one-file change recompiles one file.
include $(YADE_BUILD)/CMakeFiles/pkg_dem.dir/flags.make

SRCS := $(wildcard *.cpp)
OBJS := $(patsubst %.cpp,$(OUT)/%.o,$(SRCS))
CXX  := ccache g++

$(OUT)/libscaledem.so: $(OBJS)
	$(CXX) -shared -fopenmp -o $@.tmp $^ -L$(YADE_LIBDIR) -lyade -lpkg_common -lpkg_dem -lpkg_openfoam -Wl,-rpath,$(YADE_LIBDIR)
	mv $@.tmp $@

$(OUT)/%.o: %.cpp $(wildcard *.hpp)
	@mkdir -p $(OUT)
	$(CXX) $(CXX_DEFINES) $(CXX_INCLUDES) $(CXX_FLAGS) -I. -c $< -o $@
