# Modules in dependency order (see STYLE.md): each folder is one target vloc_<module>.
add_subdirectory(util)
add_subdirectory(testing)
add_subdirectory(geometry)
add_subdirectory(camera)
add_subdirectory(features)
add_subdirectory(dataset)
add_subdirectory(eval)
add_subdirectory(viz)
