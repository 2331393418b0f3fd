#!/bin/sh
# effect_cost.sh MCVAR: the time per pixel of one scene with all its effects
# and with each effect removed, each printed as a ratio to the
# full scene measured in the same run. The scene: a plane (glossy) under a
# quad light and a point light, a small occluder that moves over the shutter,
# a thin lens and a box filter; 32 x 32 pixels, mcvar render -e mis --spp 64
# -m 2 -t 1, the best of three runs. The time per pixel is one estimate (64
# samples) of its three channels, from render.csv's ns_per_sample (thread CPU
# time of the sampling). "without antialiasing" is a box of radius 0 (pbrt-v4's
# pixel-centre filter), so that the sample count stays.
set -eu
mcvar=${1:?usage: effect_cost.sh MCVAR}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

scene() { # name aa dof mb point area glossy occluder
    {
        echo 'TransformTimes 0 1'
        echo 'LookAt 0 -3 3  0 0 0  0 0 1'
        if [ "$3" = 1 ]; then
            echo 'Camera "perspective" "float fov" [ 40 ] "float lensradius" [ 0.1 ] "float focaldistance" [ 4 ]'
        else
            echo 'Camera "perspective" "float fov" [ 40 ]'
        fi
        echo 'Film "rgb" "integer xresolution" [ 32 ] "integer yresolution" [ 32 ]'
        echo 'Sampler "independent" "integer pixelsamples" [ 16 ]'
        if [ "$2" = 1 ]; then echo 'PixelFilter "box"'; else
            echo 'PixelFilter "box" "float xradius" [ 0 ] "float yradius" [ 0 ]'; fi
        echo 'WorldBegin'
        if [ "$7" = 1 ]; then
            echo 'Material "conductor" "rgb reflectance" [ 0.7 0.7 0.7 ] "float roughness" [ 0.05 ]'
        else
            echo 'Material "diffuse" "rgb reflectance" [ 0.5 0.5 0.5 ]'
        fi
        echo 'Shape "trianglemesh" "point3 P" [ -3 -3 0  3 -3 0  3 3 0  -3 3 0 ] "integer indices" [ 0 1 2  0 2 3 ]'
        echo 'Material "diffuse" "rgb reflectance" [ 0.5 0.5 0.5 ]'
        if [ "$6" = 1 ]; then
            echo 'AttributeBegin'
            echo '  AreaLightSource "diffuse" "rgb L" [ 5 5 5 ]'
            echo '  Shape "trianglemesh" "point3 P" [ -0.5 -0.5 2  -0.5 0.5 2  0.5 0.5 2  0.5 -0.5 2 ] "integer indices" [ 0 1 2  0 2 3 ]'
            echo 'AttributeEnd'
        fi
        [ "$5" = 1 ] && echo 'LightSource "point" "rgb I" [ 3 3 3 ] "point3 from" [ 1 0.5 1.5 ]'
        if [ "$8" = 1 ]; then
            echo 'AttributeBegin'
            [ "$4" = 1 ] && printf '%s\n' '  ActiveTransform EndTime' '  Translate 0.4 0 0' '  ActiveTransform All'
            echo '  Shape "trianglemesh" "point3 P" [ -0.2 -0.2 1  0.2 -0.2 1  0.2 0.2 1  -0.2 0.2 1 ] "integer indices" [ 0 1 2  0 2 3 ]'
            echo 'AttributeEnd'
        fi
    } > "$dir/$1.pbrt"
}

#     name                aa dof mb point area glossy occluder
scene full                1  1   1  1     1    1      1
scene no-antialiasing     0  1   1  1     1    1      1
scene no-depth-of-field   1  0   1  1     1    1      1
scene no-motion-blur      1  1   0  1     1    1      1
scene no-delta-lights     1  1   1  0     1    1      1
scene no-area-lights      1  1   1  1     0    1      1
scene no-glossy           1  1   1  1     1    0      1
scene no-occluders        1  1   0  1     1    1      0
scene none                0  0   0  0     1    0      0

spp=64
base=""
printf '%-20s %-44s %5s %10s %12s %7s\n' scene layout dims us/pixel rays/sample ratio
for name in full no-antialiasing no-depth-of-field no-motion-blur no-delta-lights \
            no-area-lights no-glossy no-occluders none; do
    best=""
    for run in 1 2 3; do
        rm -f "$dir/out/render.csv"
        "$mcvar" render "$dir/$name.pbrt" -e mis --spp $spp -m 2 -t 1 -o "$dir/out" >/dev/null 2>&1
        # drop the quoted fields (the estimator's spec has commas), then read
        # ns_per_sample (column 18) and rays_per_sample (found by its name)
        row=$(tail -n 1 "$dir/out/render.csv" | sed 's/"[^"]*"//g')
        col=$(head -n 1 "$dir/out/render.csv" | tr , '\n' | grep -nx rays_per_sample | cut -d: -f1)
        ns=$(printf '%s\n' "$row" | awk -F, '{print $18}')
        rays=$(printf '%s\n' "$row" | awk -F, -v c="$col" '{print $c}')
        if [ -z "$best" ] || [ "$(echo "$ns < $best" | bc -l)" = 1 ]; then best=$ns; fi
    done
    layout=$("$mcvar" info "$dir/$name.pbrt" 2>/dev/null | sed -n 's/^layout: //p')
    dims=$("$mcvar" info "$dir/$name.pbrt" 2>/dev/null | sed -n 's/^dims: //p')
    us=$(echo "$best * $spp * 3 / 1000" | bc -l)
    [ -z "$base" ] && base=$us
    printf '%-20s %-44s %5s %10.2f %12.3f %7.3f\n' "$name" "$layout" "$dims" "$us" "$rays" \
        "$(echo "$us / $base" | bc -l)"
done
