# Builds libscaledem.so, our YADE plugin, against a YADE build tree.
# Called by toolchain/build_plugin.sh with YADE_BUILD, YADE_LIBDIR and OUT set.
# The compile flags are YADE's own (from its pkg_dem target), so ABI and defines match.
include $(YADE_BUILD)/CMakeFiles/pkg_dem.dir/flags.make

SRCS := $(wildcard $(CURDIR)/*.cpp)
OBJS := $(patsubst $(CURDIR)/%.cpp,$(OUT)/%.o,$(SRCS))
CXX  := ccache g++

$(OUT)/libscaledem.so: $(OBJS)
	$(CXX) -shared -fopenmp -o $@.tmp $^ -L$(YADE_LIBDIR) -lyade -lpkg_common -lpkg_dem -lpkg_openfoam -Wl,-rpath,$(YADE_LIBDIR)
	mv $@.tmp $@

$(OUT)/%.o: $(CURDIR)/%.cpp $(wildcard $(CURDIR)/*.hpp)
	@mkdir -p $(OUT)
	$(CXX) $(CXX_DEFINES) $(CXX_INCLUDES) $(CXX_FLAGS) -I$(CURDIR) -c $< -o $@
