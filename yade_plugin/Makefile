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

# constants shared with Python, generated from their one home
GEN := $(OUT)/gen/ScaledemPhysics.hpp
$(GEN): ../scaledem/physics.py
	@mkdir -p $(OUT)/gen
	cd .. && /usr/bin/python3 -m scaledem.physics > $@.tmp && mv $@.tmp $@

$(OUT)/%.o: %.cpp $(wildcard *.hpp) $(GEN)
	@mkdir -p $(OUT)
	$(CXX) $(CXX_DEFINES) $(CXX_INCLUDES) $(CXX_FLAGS) -I. -I$(OUT)/gen -c $< -o $@
